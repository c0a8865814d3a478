"""The study report's Markdown (readable on GitHub), rendered from the study summary."""

from __future__ import annotations

from collections.abc import Sequence

from cassl.report.markdown import dependence_cells, table
from cassl.report.study_summary import provenance
from cassl_learner.controls import NAMES


def pct(rate: dict) -> str:
    if rate["rate"] is None:
        return "-"
    low, high = rate["ci95"]
    return f"{100 * rate['rate']:.1f}% [{100 * low:.1f}, {100 * high:.1f}] ({rate['successes']}/{rate['trials']})"


def diff(d: dict) -> str:
    low, high = d["ci95"]
    return f"{100 * d['difference']:+.1f} [{100 * low:+.1f}, {100 * high:+.1f}], p = {d['mcnemar_p']:.3g}"


def mean(m: dict, scale: float = 100.0) -> str:
    if m["ci95"] is None:
        return f"{scale * m['mean']:.1f}"
    return f"{scale * m['mean']:.1f} [{scale * m['ci95'][0]:.1f}, {scale * m['ci95'][1]:.1f}]"


def _provenance_line(study: dict) -> str:
    """What ran the replicates: one command and commit, or each seed's."""
    runs = provenance(study)
    distinct = {(r["command"], r["commit"]) for r in runs.values()}
    if len(distinct) == 1:
        command, commit = distinct.pop()
        return f"Command `{command}` at commit `{commit}`"
    return "Replicates run apart: " + "; ".join(f"seed {seed} by `{r['command']}` at commit `{r['commit']}`"
                                                for seed, r in runs.items())


def render_study(s: dict, figures: Sequence[str], montages: Sequence[str]) -> str:
    st = s["study"]
    novel = "+".join(s["novel_sets"])
    parts = [
        f"# Study {st['profile']}: {len(s['methods'])} methods, {len(s['seeds'])} replicate(s)",
        f"{_provenance_line(st)}; seeds {', '.join(map(str, s['seeds']))}. "
        f"Paired evaluation: every model greedy on the same placements "
        f"({', '.join(f'Set {k} {v}' for k, v in s['placements'].items())}; novel objects: {novel}). "
        "Rates with Wilson 95% intervals; differences against cassl on the same placements with a 95% bootstrap "
        "interval over placements and an exact McNemar p-value. Every number is computed from the replicates' "
        "results.json.",
        aggregate_section(s),
        *([baselines_aggregate_section(s)] if s.get("aggregate_baselines") else []),
        *([] if "centre" in s.get("aggregate_baselines", {}) else [NOT_MEASURED]),
    ]
    for r in s["replicates"]:
        parts += replicate_sections(s, r, figures)
    parts.append(paper_section(s))
    parts += ["## Figures", *[f"![{f}]({f})" for f in figures if not f.startswith("s2_")],
              *[f"![{m}]({m})" for m in montages]]
    return "\n\n".join(parts) + "\n"


def aggregate_section(s: dict) -> str:
    head = ["model", f"novel ({'+'.join(s['novel_sets'])}) mean", *[f"Set {k} mean" for k in s["sets"]],
            "vs cassl, placements resampled", "vs cassl, across seeds (t)"]
    rows = []
    for name, a in s["aggregate"].items():
        v = a.get("vs_cassl")
        rows.append([name, mean(a["novel_mean"]), *[mean(a["sets_mean"][k]) for k in s["sets"]],
                     diff(v) if v else "-", mean(a["vs_cassl_seeds"]) if v else "-"])
    n = len(s["seeds"])
    return ("## Table III analogue, all replicates\n\n" + table(head, rows) +
            f"\n\nMeans over {n} replicate(s) in points (t 95% interval across seeds when there are several). The "
            "paired test pools the discordant placements of every replicate (stratified by seed).")


def replicate_sections(s: dict, r: dict, figures: Sequence[str]) -> list[str]:
    seed = r["seed"]
    out = [f"## Replicate seed {seed}",
           f"Quasi-random batch: {pct(r['batch'])}. cassl and importance_first rank the indices from the "
           f"{r['sensitivity_source']}, cassl_surrogate those from the other source."]
    head = ["control", *[f"{src} {k}" for src in r["indices"] for k in ("S1", "ST")]]
    rows = [[c, *[f"{d[k][c]:.3f} ± {d[k + '_conf'][c]:.3f}" for d in r["indices"].values() for k in ("S1", "ST")]]
            for c in NAMES]
    out.append(f"### Sensitivity (Table II analogue), seed {seed}\n\n" + table(head, rows) +
               (f"\n\n![S2](s2_seed_{seed}.png)" if f"s2_seed_{seed}.png" in figures else ""))
    lines = []
    for m, o in r["orders"].items():
        if not o["order"]:
            continue
        steps = "; ".join(f"{'+'.join(step['chosen'])} (E {step['E']:.3f})" for step in o["steps"])
        lines.append(f"- {m}: {', '.join(o['order'])}" + (f" — Eqn. 2 steps: {steps}" if steps else ""))
    out.append(f"### Orders, seed {seed}\n\n" + "\n".join(lines))
    head = ["model", "training trials", *[f"Set {k}" for k in s["sets"]], "novel", "novel vs cassl"]
    rows = [[name, pct(m["training"]) if "training" in m else "-", *[pct(m["sets"][k]) for k in s["sets"]],
             pct(m["novel"]), diff(m["vs_cassl"]["novel"]) if "vs_cassl" in m else "-"]
            for name, m in r["models"].items()]
    out.append(f"### Methods (Table III analogue), seed {seed}\n\n" + table(head, rows))
    if "baselines" in r:
        out.append(baselines_section(s, r))
    if r.get("image_dependence"):
        out.append(dependence_section(r))
    if r["stages"]:
        sets = [k for k in next(iter(r["stages"].values()))[0] if k != "stage"]
        head = ["method", *[f"CL{k}" for k in range(7)]]
        rows = [[f"{m} (Set {k})", *[f"{100 * row[k]['rate']:.0f}" for row in rows_]]
                for m, rows_ in r["stages"].items() for k in sets]
        n = {k: next(iter(r["stages"].values()))[0][k]["trials"] for k in sets}
        out.append(f"### After each stage (Fig. 6 analogue), seed {seed}\n\n" + table(head, rows) +
                   f"\n\nSuccess in % on the first {', '.join(f'{v} placements of Set {k}' for k, v in n.items())} "
                   "(the same placements for every stage; ±10-20 points at these sizes).")
    if r.get("stability"):
        out.append(stability_section(r))
    if r["timing"]:
        rows = [[u, f"{t['seconds'] / 60:.1f}", t["trials_run"],
                 f"{60 * t['trials_run'] / t['seconds']:.1f}" if t["seconds"] else "-"] for u, t in r["timing"].items()]
        out.append(f"### Timing, seed {seed}\n\n" + table(["unit", "minutes", "trials run", "trials/min"], rows) +
                   "\n\nWall time of the processes that ran each unit (trainings included; resumes add up).")
    return out


BASELINE_WORDS = {"blind": "blind M0: the same network and data, every input one constant image",
                  "modal": "M0's most frequent greedy control vector, held constant",
                  "centre": "the centre constant: M0's most frequent greedy control vector at the box's centre"}
NOT_MEASURED = ("The centre constant (M0's most frequent greedy control vector held constant at the detection box's "
                "centre, the strongest policy here that ignores the image) was not measured in this study: it "
                "predates that baseline.")


def baseline_label(name: str, training_seed: int | None = None) -> str:
    if name.startswith("M0_t"):
        return f"{name}: M0 retrained" + (f" with training seed {training_seed}" if training_seed is not None else "")
    return f"{name} ({BASELINE_WORDS.get(name, name)})"


def baselines_aggregate_section(s: dict) -> str:
    novel = "+".join(s["novel_sets"])
    rows = [[baseline_label(n), mean(a["novel_mean"]), diff(a["vs_M0"]), mean(a["vs_M0_seeds"])]
            for n, a in s["aggregate_baselines"].items()]
    return ("## Baselines against M0, all replicates\n\n" + table(
        ["model", f"novel ({novel}) mean", "vs M0, placements resampled", "vs M0, across seeds (t)"], rows) +
            "\n\nA learned model is worth its image only by what it scores above the blind baselines on the same "
            "placements; M0 retrained with another training seed shows how far training alone moves a model.")


def baselines_section(s: dict, r: dict) -> str:
    b = r["baselines"]
    rows = [[baseline_label(n, m["training_seed"]), pct(m["novel"]), diff(m["vs_M0"])] for n, m in b["models"].items()]
    t = b["training_seeds"]
    line = ""
    if len(t["models"]) > 1:
        line = (f"\n\nTraining seeds ({', '.join(t['models'])}): novel rates "
                f"{', '.join(f'{100 * x:.1f}%' for x in t['rates'])}, range {100 * t['range']:.1f} points, mean "
                f"{mean(t['mean'])}; each retrained M0 disagrees with M0 on "
                f"{', '.join(f'{100 * x:.0f}%' for x in t['disagreement'])} of the placements.")
    return (f"### Baselines and training seeds, seed {r['seed']}\n\n" +
            table(["model", f"novel ({'+'.join(s['novel_sets'])})", "vs M0 (same placements)"], rows) + line)


def dependence_section(r: dict) -> str:
    rows = [[name, d["trials"], *dependence_cells(d)] for name, d in r["image_dependence"].items()]
    return (f"### Image dependence, seed {r['seed']}\n\n" +
            table(["model", "placements", *NAMES, "theta ~ yaw (elongated objects)"], rows) +
            "\n\nPer control: the bins the greedy choices used over the placements (of the bins there are) and the "
            "share of the most frequent one (a policy blind to the image uses one). Theta ~ yaw: the mean axial "
            "correlation of the hand's closing direction with the object's yaw on the elongated objects "
            "(cassl.report.image_dependence).")


def stability_section(r: dict) -> str:
    rows = []
    for source, st in r["stability"].items():
        for rule in ("eqn2", "importance_first"):
            d = st[rule]
            first = ", ".join(f"{c} {100 * v:.0f}%" for c, v in sorted(d["first"].items(), key=lambda kv: -kv[1]) if v)
            rows.append([source, rule, ", ".join(d["order"]), f"{100 * d['same_order']:.0f}%", first,
                         f"{', '.join(d['most_common'])} ({100 * d['most_common_share']:.0f}%)"])
    n = next(iter(r["stability"].values()))["resamples"]
    return (f"### Ranking stability, seed {r['seed']}\n\n" + table(
        ["indices", "order rule", "order of the batch", "same order", "first control", "most common order"], rows) +
            f"\n\n{n} bootstrap resamples of the batch's base samples (each re-analysed, the surrogate refitted).")


def paper_section(s: dict) -> str:
    rows = [[m, f"{100 * v['same_sign_as_powered']:.0f}%", f"{100 * v['significant_at_0.05']:.0f}%"]
            for m, v in s["paper_cells"].items()]
    cell = next(iter(s["paper_cells"].values()))["cell"] if s["paper_cells"] else 50
    return (f"## With the paper's {cell} trials a cell\n\n" + table(
        ["method vs cassl", "same sign as the powered difference", "Fisher p < 0.05"], rows) +
            f"\n\nEach model's {cell} trials drawn at random (unpaired, as the paper's cells) from its novel-object "
            "placements, many times per replicate.")
