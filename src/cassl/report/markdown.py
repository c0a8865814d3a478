"""report.md: the summary's numbers as markdown tables, with the figures embedded."""

from __future__ import annotations

from collections.abc import Sequence

from cassl.report.run_folder import RESULTS, TIMES


def render(summary: dict, figures: Sequence[str]) -> str:
    """The whole report; `figures` are the file names written beside it."""
    sections = [header(summary), phases_section(summary), stages_section(summary, figures),
                sensitivity_section(summary, figures), curriculum_section(summary),
                evaluation_section(summary, figures), timing_section(summary)]
    return "\n\n".join(sections) + "\n"


def header(s: dict) -> str:
    lines = [f"# CASSL run report: {s['run_dir']}", "",
             f"- profile: {s['profile'] or 'unknown'}",
             f"- session: {', '.join(s['sessions'])}",
             f"- bags: {', '.join(s['bags'])}",
             f"- trials: {s['trials']}"]
    if s["missing"]:
        lines.append("- missing: " + "; ".join(f"{name}.json ({RESULTS[name]})" for name in s["missing"]))
    lines += [f"- warning: {w}" for w in s["warnings"]]
    return "\n".join(lines)


def table(head: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def number(value: float | None, digits: int = 3) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def percent(value: float | None) -> str:
    return "–" if value is None else f"{value:.1%}"


def image(name: str, figures: Sequence[str], alt: str) -> list[str]:
    return [f"![{alt}]({name})"] if name in figures else []


def missing(name: str) -> str:
    return f"*{name}.json missing: {RESULTS[name]}.*"


def phases_section(s: dict) -> str:
    seen = [o for o in s["outcomes"] if any(p["outcomes"].get(o) for p in s["phases"])]
    seen += sorted({o for p in s["phases"] for o, n in p["outcomes"].items() if n and o not in s["outcomes"]})
    rows = [[p["phase"], p["trials"], *(p["outcomes"].get(o, 0) for o in seen)] for p in s["phases"]]
    return "## Trials by phase and outcome\n\n" + table(["phase", "trials", *seen], rows)


def stages_section(s: dict, figures: Sequence[str]) -> str:
    rows = [[r["stage"], r["dimension"] or ("quasi-random batch" if r["stage"] == 0 else "–"), r["trials"],
             r["successes"], percent(r["success_rate"])] for r in s["stages"]]
    parts = ["## Success rate per stage",
             "Stage 0 is the quasi-random sensitivity batch; stage k learns the k-th control of the curriculum.",
             table(["stage", "dimension", "trials", "successes", "success rate"], rows) if rows
             else "*no sensitivity or curriculum trials.*"]
    parts += image("learning_curve.png", figures, "learning curve") + image("outcomes.png", figures, "outcomes")
    return "\n\n".join(parts)


def sensitivity_section(s: dict, figures: Sequence[str]) -> str:
    parts = ["## Sensitivity indices"]
    sens = s["sensitivity"]
    if sens is None:
        return "\n\n".join(parts + [missing("indices")])
    parts.append(f"Indices the run used: {sens['source']}; {sens['labelled']} of {sens['design_rows']} design "
                 f"rows labelled, success rate {percent(sens['success_rate'])}. ± is the 95% bootstrap half-width.")
    for source, rows in sens["indices"].items():
        parts.append(f"### {source}" + (" (used)" if source == sens["source"] else ""))
        parts.append(table(["control", "S1", "± S1", "ST", "± ST"],
                           [[r["dimension"], number(r["S1"]), number(r["S1_conf"]), number(r["ST"]),
                             number(r["ST_conf"])] for r in rows]))
    return "\n\n".join(parts + image("sensitivity.png", figures, "sensitivity indices"))


def curriculum_section(s: dict) -> str:
    parts = ["## Curriculum"]
    c = s["curriculum"]
    if c is None:
        return "\n\n".join(parts + [missing("curriculum")])
    how = "fixed by the profile" if c["fixed"] else "ranked by Eqn. 2 (E: energy of the chosen step)"
    parts.append(f"Order: {' → '.join(c['order'])}, {how}.")
    parts.append(table(["step", "chosen", "E", "remaining"],
                       [[st["step"], ", ".join(st["chosen"]), number(st["E"]), ", ".join(st["remaining"])]
                        for st in c["steps"]]))
    return "\n\n".join(parts)


def evaluation_section(s: dict, figures: Sequence[str]) -> str:
    parts = ["## Evaluation"]
    rows = s["evaluation"]
    if rows is None:
        return "\n\n".join(parts + [missing("evaluation")])
    sets = sorted({r["set"] for r in rows})
    models = list(dict.fromkeys(r["model"] for r in rows))
    cell = {(r["model"], r["set"]): f"{percent(r['success_rate'])} ({r['successes']}/{r['trials']})" for r in rows}
    parts.append("Success rate (successes/trials) of each model on each evaluation set.")
    parts.append(table(["model", *sets], [[m, *(cell.get((m, x), "–") for x in sets)] for m in models]))
    return "\n\n".join(parts + image("evaluation.png", figures, "evaluation") + [image_dependence_section(s)])


def image_dependence_section(s: dict) -> str:
    rows = s.get("image_dependence") or []
    if not rows:
        return "### Image dependence\n\nNo evaluation trials yet."
    controls = list(rows[0]["bin_usage"])
    body = [[r["model"], r["trials"], *dependence_cells(r)] for r in rows]
    return "\n\n".join([
        "### Image dependence",
        "Per control: bins the model's greedy choices used over its evaluation trials (of the bins there are) and "
        "the share of the most frequent one; a policy that ignores the image uses one. Theta ~ yaw: the mean axial "
        "correlation of the hand's closing direction with the object's yaw over the elongated objects "
        "(their number), 1 when the hand turns with the object.",
        table(["model", "trials", *controls, "theta ~ yaw"], body)])


def dependence_cells(d: dict) -> list[str]:
    """One model's image dependence (cassl.report.image_dependence) as table cells: per control bins used of the
    bins there are and the modal share, then theta ~ yaw with the number of elongated objects."""
    t = d["theta"]
    return [*(f"{u['bins_used']}/{u['bins']}, {percent(u['modal_fraction'])}" for u in d["bin_usage"].values()),
            "–" if t["mean_correlation"] is None else f"{t['mean_correlation']:.2f} ({t['elongated']})"]


def timing_section(s: dict) -> str:
    t = s["timing"]
    rows = [[r["phase"], r["trials"], *(number(r[step], 2) for step in TIMES), number(r["trials_per_minute"], 1)]
            for r in t["rows"]]
    return "\n\n".join([
        "## Timing",
        "Mean seconds per trial step; trials/min at that mean total time.",
        table(["phase", "trials", *(f"{step} [s]" for step in TIMES), "trials/min"], rows),
        f"Wall clock from the first trial's end to the last's: {number(t['wall_clock_minutes'], 1)} min, "
        f"{number(t['wall_clock_trials_per_minute'], 1)} trials/min (training pauses included).",
    ])
