"""The report's PNG figures (matplotlib, drawn off-screen without pyplot, so no display is needed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from cassl.report.run_folder import Trial
from cassl.report.summary import outcome_name
from cassl_base.codes import Outcome, Phase

FIGURES = ("learning_curve.png", "outcomes.png", "sensitivity.png", "evaluation.png")
DPI = 120
FAILURE_COLOURS = ("tab:orange", "tab:purple", "tab:red", "tab:brown", "tab:blue", "tab:pink", "tab:olive",
                   "tab:cyan", "tab:gray")


def write_figures(summary: dict, trials: list[Trial], out: Path) -> list[Path]:
    """Draw every figure the summary has data for into `out`; remove stale ones it has none for."""
    drawn = {"learning_curve.png": learning_curve(summary, trials), "outcomes.png": outcomes(summary),
             "sensitivity.png": sensitivity(summary), "evaluation.png": evaluation(summary)}
    written = []
    for name in FIGURES:
        path = out / name
        if drawn[name] is None:
            path.unlink(missing_ok=True)
        else:
            drawn[name].savefig(path, dpi=DPI)
            written.append(path)
    return written


def stage_label(row: dict) -> str:
    return f"{row['stage']}: {row['dimension'] or ('batch' if row['stage'] == 0 else '?')}"


def learning_curve(summary: dict, trials: list[Trial]) -> Figure | None:
    """Success rate over a trailing window and cumulatively, over the learning trials in trial order."""
    learning = sorted((t for t in trials if t.phase in (Phase.SENSITIVITY, Phase.CURRICULUM)),
                      key=lambda t: (t.session, t.trial_id))
    if not learning:
        return None
    success = np.array([t.success for t in learning], dtype=float)
    window = int(np.clip(len(success) // 10, 5, 50))
    sums = np.cumsum(np.concatenate([[0.0], success]))
    index = np.arange(1, len(success) + 1)
    trailing = (sums[index] - sums[np.maximum(index - window, 0)]) / np.minimum(index, window)
    fig = Figure(figsize=(9, 4.5), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(index, trailing, label=f"last {window} trials")
    ax.plot(index, sums[1:] / index, "--", label="cumulative")
    stages = [t.stage for t in learning]
    labels = {r["stage"]: stage_label(r) for r in summary["stages"]}
    for stage in dict.fromkeys(stages):
        start = stages.index(stage) + 1
        ax.axvline(start, color="grey", lw=0.8, ls=":")
        ax.text(start, 1.02, labels[stage], rotation=45, fontsize=8, ha="left", va="bottom",
                transform=ax.get_xaxis_transform())
    ax.set(xlabel="trial (sensitivity batch, then curriculum stages)", ylabel="success rate", ylim=(0, 1),
           xlim=(1, max(len(success), 2)))
    ax.legend(loc="upper left")
    return fig


def outcomes(summary: dict) -> Figure | None:
    """Trials per outcome, stacked, per stage."""
    rows = summary["stages"]
    if not rows:
        return None
    names = [o for o in dict.fromkeys(o for r in rows for o in r["outcomes"]) if any(r["outcomes"][o] for r in rows)]
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.add_subplot()
    x = np.arange(len(rows))
    bottom = np.zeros(len(rows))
    for name in names:
        counts = np.array([r["outcomes"][name] for r in rows], dtype=float)
        ax.bar(x, counts, bottom=bottom, label=name, color=outcome_colour(name, summary["outcomes"]))
        bottom += counts
    ax.set_xticks(x, [stage_label(r) for r in rows])
    ax.set(xlabel="stage: dimension", ylabel="trials", title="outcomes per stage")
    ax.legend(fontsize=8)
    return fig


def outcome_colour(name: str, known: list[str]) -> str:
    """The same colour for an outcome in every report: success green, failures never green."""
    if name == outcome_name(Outcome.SUCCESS):
        return "tab:green"
    failures = [o for o in known if o != outcome_name(Outcome.SUCCESS)]
    return FAILURE_COLOURS[failures.index(name) % len(FAILURE_COLOURS) if name in failures else -1]


def sensitivity(summary: dict) -> Figure | None:
    """S1 and ST per control, with their 95% half-widths, of the indices the curriculum used."""
    if summary["sensitivity"] is None:
        return None
    source = summary["sensitivity"]["source"]
    rows = summary["sensitivity"]["indices"].get(source) or next(iter(summary["sensitivity"]["indices"].values()))
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.add_subplot()
    x = np.arange(len(rows))
    for offset, key in ((-0.2, "S1"), (0.2, "ST")):
        values = [np.nan if r[key] is None else r[key] for r in rows]
        errors = [0.0 if r[f"{key}_conf"] is None else r[f"{key}_conf"] for r in rows]
        ax.bar(x + offset, values, 0.4, yerr=errors, capsize=3, label=key)
    ax.axhline(0, color="black", lw=0.6)
    ax.set_xticks(x, [r["dimension"] for r in rows])
    ax.set(ylabel="Sobol index", title=f"sensitivity indices ({source}), ± 95% bootstrap half-width")
    ax.legend()
    return fig


def evaluation(summary: dict) -> Figure | None:
    """Success rate per evaluation set, one bar per model, labelled successes/trials; the quasi-random batch's
    rate (random controls, stage 0) as a dashed line for scale."""
    rows = summary["evaluation"]
    if not rows:
        return None
    sets = sorted({r["set"] for r in rows})
    models = list(dict.fromkeys(r["model"] for r in rows))
    width = 0.8 / len(models)
    fig = Figure(figsize=(max(5, 1.5 * len(sets) * len(models)), 4.5), layout="constrained")
    ax = fig.add_subplot()
    for i, model in enumerate(models):
        mine = {r["set"]: r for r in rows if r["model"] == model}
        x = np.arange(len(sets)) + (i - (len(models) - 1) / 2) * width
        rates = [(mine[s]["success_rate"] or 0.0) if s in mine else np.nan for s in sets]
        bars = ax.bar(x, rates, width, label=model)
        ax.bar_label(bars, [f"{mine[s]['successes']}/{mine[s]['trials']}" if s in mine else "" for s in sets],
                     fontsize=8)
    batch = next((r for r in summary["stages"] if r["stage"] == 0 and r["success_rate"] is not None), None)
    if batch is not None:
        ax.axhline(batch["success_rate"], color="grey", linestyle="--", linewidth=1,
                   label=f"quasi-random batch ({batch['success_rate']:.0%})")
    ax.set_xticks(np.arange(len(sets)), sets)
    ax.set(xlabel="evaluation set", ylabel="success rate", ylim=(0, 1.1), title="evaluation")
    ax.legend()
    return fig
