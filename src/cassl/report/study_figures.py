"""The study report's PNG figures (matplotlib off-screen), from the study summary and the trial records."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from cassl_learner.controls import NAMES
from cassl_learner.datasets import TrialRecord

DPI = 120


def write_study_figures(summary: dict, out: Path) -> list[Path]:
    figures = {"methods.png": methods_figure(summary), "stages.png": stages_figure(summary),
               "learning_curves.png": learning_figure(summary)}
    figures.update({f"s2_seed_{r['seed']}.png": s2_figure(r) for r in summary["replicates"]})
    written = []
    for name, figure in figures.items():
        if figure is not None:
            figure.savefig(out / name, dpi=DPI)
            written.append(out / name)
    return written


def _errorbar(ax, x, rate: dict, **kw) -> None:
    low, high = rate["ci95"]
    ax.errorbar([x], [rate["rate"]], yerr=[[rate["rate"] - low], [high - rate["rate"]]], fmt="o", capsize=3, **kw)


def methods_figure(s: dict) -> Figure:
    """Table III as a plot: each model's success on each set and on the pooled novel objects, per replicate."""
    names = ["M0", *s["methods"]]
    columns = [*s["sets"], "novel"]
    fig = Figure(figsize=(2.2 + 1.1 * len(names), 3.2 * len(columns) / 2 + 1))
    axes = fig.subplots(len(columns), 1, sharex=True, squeeze=False)[:, 0]
    for ax, column in zip(axes, columns):
        for j, r in enumerate(s["replicates"]):
            for i, name in enumerate(names):
                row = r["models"][name]
                rate = row["novel"] if column == "novel" else row["sets"][column]
                _errorbar(ax, i + 0.12 * (j - (len(s["replicates"]) - 1) / 2), rate, color=f"C{j}",
                          label=f"seed {r['seed']}" if i == 0 else None)
        ax.set_ylabel(f"{'novel (' + '+'.join(s['novel_sets']) + ')' if column == 'novel' else 'Set ' + column}")
        ax.set_ylim(0, 1)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="upper left")
    axes[-1].set_xticks(range(len(names)), names, rotation=30, ha="right", fontsize=8)
    fig.suptitle("greedy success per model, Wilson 95% intervals")
    fig.tight_layout()
    return fig


def stages_figure(s: dict) -> Figure | None:
    """Fig. 6: success after each stage CL0..CL6 of the curriculum methods, on each set's stage prefix."""
    first = s["replicates"][0]["stages"]
    if not first:
        return None
    sets = [k for k in next(iter(first.values()))[0] if k != "stage"]
    fig = Figure(figsize=(5 * len(sets), 3.6))
    axes = fig.subplots(1, len(sets), squeeze=False)[0]
    for ax, name in zip(axes, sets):
        for i, method in enumerate(first):
            rates = np.array([[row[name]["rate"] for row in r["stages"][method]] for r in s["replicates"]])
            ax.plot(range(rates.shape[1]), rates.mean(axis=0), "o-", color=f"C{i}", label=method)
        n = first[next(iter(first))][0][name]["trials"]
        ax.set_title(f"Set {name}: first {n} placements (mean of {len(s['replicates'])} replicate(s))", fontsize=9)
        ax.set_xlabel("curriculum stage CLk")
        ax.set_ylim(0, 1)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("greedy success")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def learning_figure(s: dict) -> Figure:
    """Every method's success on its own post-batch trials, over a trailing window, replicates overlaid."""
    fig = Figure(figsize=(7, 4))
    ax = fig.subplots()
    for i, method in enumerate(s["methods"]):
        for j, r in enumerate(s["replicates"]):
            points = r["learning"][method]
            x = [0, *[p["trials"] for p in points]]
            y = [r["batch"]["rate"], *[p["step"]["rate"] for p in points]]
            ax.step(x, y, where="pre", color=f"C{i}", alpha=1.0 if j == 0 else 0.4,
                    label=method if j == 0 else None)
    ax.set_xlabel("trials after the batch")
    ax.set_ylabel("success of the step's trials")
    ax.set_title("learning curves (step at 0: the quasi-random batch)")
    ax.set_ylim(0, 1)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def s2_figure(r: dict) -> Figure | None:
    """The second-order indices S2 of one replicate's batch, from the trials and from the surrogate."""
    sources = [k for k in ("trials", "surrogate") if r["indices"].get(k, {}).get("S2")]
    if not sources:
        return None
    fig = Figure(figsize=(4.6 * len(sources), 4))
    axes = fig.subplots(1, len(sources), squeeze=False)[0]
    for ax, source in zip(axes, sources):
        s2 = np.array([[np.nan if v is None else v for v in row] for row in _matrix(r["indices"][source]["S2"])])
        image = ax.imshow(s2, cmap="coolwarm", vmin=-np.nanmax(np.abs(s2)), vmax=np.nanmax(np.abs(s2)))
        ax.set_xticks(range(len(NAMES)), NAMES, rotation=45, fontsize=8)
        ax.set_yticks(range(len(NAMES)), NAMES, fontsize=8)
        for i in range(len(NAMES)):
            for j in range(len(NAMES)):
                if np.isfinite(s2[i, j]):
                    ax.text(j, i, f"{s2[i, j]:.2f}", ha="center", va="center", fontsize=6)
        ax.set_title(f"S2 from the {source} (seed {r['seed']})", fontsize=9)
        fig.colorbar(image, ax=ax, shrink=0.8)
    fig.tight_layout()
    return fig


def _matrix(s2: dict) -> list[list]:
    """S2 as a K x K list from indices.json's {control: {control: value}} (None on the diagonal)."""
    return [[s2.get(a, {}).get(b) if a != b else None for b in NAMES] for a in NAMES]


def montage(records: Sequence[TrialRecord], title: str, per_row: int = 8) -> Figure | None:
    """The crops the policy saw, successes on top and failures below, with the patch centre and the controls."""
    wins = [r for r in records if r.success][:per_row]
    losses = [r for r in records if not r.success][:per_row]
    if not wins and not losses:
        return None
    fig = Figure(figsize=(1.8 * per_row, 4.6))
    axes = fig.subplots(2, per_row, squeeze=False)
    for row, (label, chosen) in enumerate((("success", wins), ("failure", losses))):
        for col in range(per_row):
            ax = axes[row, col]
            ax.axis("off")
            if col >= len(chosen):
                continue
            r = chosen[col]
            ax.imshow(r.crop)
            ax.plot([r.patch[0] - r.crop_roi[0]], [r.patch[1] - r.crop_roi[1]], "+", color="yellow", markersize=10)
            v = r.values
            ax.set_title(f"{label} {r.object_id}\nθ{np.degrees(v[0]):.0f} α{np.degrees(v[1]):.0f} "
                         f"β{np.degrees(v[2]):.0f}\nh{v[3]:.2f} m{int(v[4])} f{v[5]:.0f}", fontsize=6)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig
