"""The numbers of a study's report, computed from its replicates' compact results (seed_S/results.json).

Read from a study folder or from its committed copy under docs/results/ (the same files): study.json and
seed_S/results.json. Nothing here is typed in: every rate, interval and test comes from the outcomes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cassl.report.image_dependence import Choice, image_dependence
from cassl.report.run_folder import read_json
from cassl.report.stats import mean_interval, paired_difference, rate_with_interval
from cassl_base.errors import ConfigError
from cassl_learner.controls import NAMES

REFERENCE = "cassl"
PAPER_CELL = 50  # the paper's trials per evaluation cell
PAPER_DRAWS = 2000


def read_study(folder: Path) -> tuple[dict, list[dict]]:
    """study.json and each replicate's results.json, in seed order; ConfigError if there are none."""
    if not (folder / "study.json").is_file():
        raise ConfigError(f"{folder}: not a study folder (no study.json)")
    study = read_json(folder / "study.json")
    replicates = [read_json(path) for path in sorted(folder.glob("seed_*/results.json"),
                                                     key=lambda p: int(p.parent.name[5:]))]
    if not replicates:
        raise ConfigError(f"{folder}: no replicate has results yet (seed_S/results.json)")
    return study, replicates


def provenance(study: dict) -> dict[str, dict]:
    """Each replicate's command, commit and robots by seed (str): study.json's `replicates` (a merged
    compact copy), else the one command and commit that ran them all."""
    if "replicates" in study:
        return study["replicates"]
    return {str(seed): {"command": study["command"], "commit": study["commit"], "robots": study.get("robots")}
            for seed in study["seeds"]}


def outcomes(model: dict, sets: list[str]) -> np.ndarray:
    """A model's 0/1 outcomes on the given sets, concatenated in placement order."""
    return np.concatenate([np.asarray(model["sets"][s]["success"], dtype=int) for s in sets])


def final_models(replicate: dict) -> dict[str, dict]:
    """M0 and each method's final model, by name."""
    return {"M0": replicate["M0"], **{m: r["models"][r["final"]] for m, r in replicate["methods"].items()}}


def build_study_summary(study: dict, replicates: list[dict]) -> dict:
    sets = list(replicates[0]["M0"]["sets"])
    novel = list(replicates[0]["novel_sets"])
    methods = [m for m in study["methods"] if all(m in r["methods"] for r in replicates)]
    return {
        "study": study, "seeds": [r["seed"] for r in replicates], "sets": sets, "novel_sets": novel,
        "placements": {s: len(replicates[0]["M0"]["sets"][s]["success"]) for s in sets},
        "methods": methods,
        "replicates": [replicate_summary(r, methods, sets, novel) for r in replicates],
        "aggregate": aggregate(replicates, methods, sets, novel),
        **({"aggregate_baselines": aggregate_baselines(replicates, novel)}
           if all("baselines" in r for r in replicates) else {}),
        "paper_cells": paper_cells(replicates, methods, novel),
    }


def replicate_summary(r: dict, methods: list[str], sets: list[str], novel: list[str]) -> dict:
    models = final_models(r)
    rows = {}
    reference = models.get(REFERENCE)
    for name, model in models.items():
        if name != "M0" and name not in methods:
            continue
        row = {"sets": {s: _rate(model["sets"][s]["success"]) for s in sets},
               "novel": _rate(outcomes(model, novel))}
        if name != "M0":
            steps = r["methods"][name]["steps"]
            row["training"] = _rate([v for st in steps for v in st["success"]])
        if reference is not None and name != REFERENCE:
            row["vs_cassl"] = {"novel": paired_difference(outcomes(model, novel), outcomes(reference, novel)),
                               **{s: paired_difference(outcomes(model, [s]), outcomes(reference, [s])) for s in sets}}
        rows[name] = row
    return {
        "seed": r["seed"], "batch": _rate(r["batch"]["success"]), "sensitivity_source": r["sensitivity_source"],
        "indices": _indices(r["indices"]), "stability": r.get("stability"),
        "orders": {m: {"order": r["methods"][m]["order"],
                       "steps": (r["methods"][m]["curriculum"] or {}).get("steps", [])} for m in methods},
        "models": rows, "stages": stage_rows(r, methods),
        "learning": {m: learning_points(r["methods"][m]["steps"]) for m in methods},
        "timing": r.get("timing", {}),
        **({"baselines": baseline_rows(r, novel)} if "baselines" in r else {}),
        **({"image_dependence": dependence_rows(r, methods)} if _has_choices(r["M0"]) else {}),
    }


def baseline_rows(r: dict, novel: list[str]) -> dict:
    """Each baseline's novel-object rate and its paired difference from M0; the spread of M0's training seeds."""
    m0 = outcomes(r["M0"], novel)
    mine = {name: outcomes(b, novel) for name, b in r["baselines"].items()}
    rows = {name: {"novel": _rate(v), "vs_M0": paired_difference(v, m0), "training_seed": r["baselines"][name].get(
        "training_seed")} for name, v in mine.items()}
    seeds = {"M0": m0, **{n: v for n, v in mine.items() if n.startswith("M0_t")}}
    rates = [float(v.mean()) for v in seeds.values()]
    spread = {"models": list(seeds), "rates": [round(x, 4) for x in rates], "mean": mean_interval(rates),
              "range": round(max(rates) - min(rates), 4),
              "disagreement": [round(float((v != m0).mean()), 4) for n, v in seeds.items() if n != "M0"]}
    return {"models": rows, "training_seeds": spread}


def _has_choices(model: dict) -> bool:
    return all("bins" in v for v in model["sets"].values())  # results written before the choices were kept: no


def dependence_rows(r: dict, methods: list[str]) -> dict:
    """Image dependence (cassl.report.image_dependence) of M0, the baselines and each method's final model, over
    all their evaluation placements."""
    finals = final_models(r)
    models = {"M0": finals["M0"], **r.get("baselines", {}), **{m: finals[m] for m in methods}}
    out = {}
    for name, model in models.items():
        if _has_choices(model):
            choices = [Choice(obj, yaw, tuple(b), tuple(box)) for v in model["sets"].values()
                       for obj, yaw, b, box in zip(v["object"], v["yaw"], v["bins"], v["box"])]
            out[name] = image_dependence(choices)
    return out


def _rate(success) -> dict:
    values = np.asarray(success, dtype=int)
    return rate_with_interval(int(values.sum()), len(values))


def _indices(indices_json: dict) -> dict:
    out = {}
    for source in ("trials", "surrogate"):
        d = indices_json.get(source)
        if d is None:
            continue
        out[source] = {key: {c: d[key][c] for c in NAMES} for key in ("S1", "S1_conf", "ST", "ST_conf") if key in d}
        out[source]["S2"] = d.get("S2")
        out[source]["S2_conf"] = d.get("S2_conf")
    return out


def stage_rows(r: dict, methods: list[str]) -> dict[str, list[dict]]:
    """Fig. 6's points: per curriculum method, CL0..CL6 on the stage prefix of each set (CL0 is M0 and the last
    stage the final model, cut to the same prefix)."""
    out = {}
    for m in methods:
        models = r["methods"][m]["models"]
        if len(models) < 2:  # not a curriculum method
            continue
        final = int(r["methods"][m]["final"][1:])
        prefix = {s: len(v["index"]) for s, v in models["M1"]["sets"].items()}
        rows = []
        for k in range(final + 1):
            model = r["M0"] if k == 0 else models[f"M{k}"]
            rows.append({"stage": k, **{s: _rate(model["sets"][s]["success"][:n]) for s, n in prefix.items()}})
        out[m] = rows
    return out


def learning_points(steps: list[dict], window: int = 60) -> list[dict]:
    """Success of the method's own trials after the batch: per step, and over a trailing window."""
    points, seen = [], []
    for st in steps:
        seen += st["success"]
        points.append({"label": st["label"], "trials": len(seen), "step": _rate(st["success"]),
                       "window": _rate(seen[-window:])})
    return points


def aggregate(replicates: list[dict], methods: list[str], sets: list[str], novel: list[str]) -> dict:
    """Per method over the replicates: the mean novel-object rate, and the paired difference against cassl
    (placements resampled jointly over replicates, McNemar stratified by replicate; t interval across seeds)."""
    out = {}
    for name in ["M0", *methods]:
        models = [final_models(r)[name] for r in replicates]
        rates = [float(outcomes(m, novel).mean()) for m in models]
        row = {"novel_mean": mean_interval(rates), "sets_mean": {
            s: mean_interval([float(np.mean(m["sets"][s]["success"])) for m in models]) for s in sets}}
        if name != REFERENCE and REFERENCE in methods:
            refs = [final_models(r)[REFERENCE] for r in replicates]
            mine = np.stack([outcomes(m, novel) for m in models])
            theirs = np.stack([outcomes(m, novel) for m in refs])
            row["vs_cassl"] = paired_difference(mine, theirs)
            row["vs_cassl_seeds"] = mean_interval(list(mine.mean(axis=1) - theirs.mean(axis=1)), (-1.0, 1.0))
        out[name] = row
    return out


def paper_cells(replicates: list[dict], methods: list[str], novel: list[str], seed: int = 0) -> dict:
    """What 50 unpaired trials a cell (the paper's protocol) would conclude, against the powered paired test:
    each model's 50 trials drawn at random from its novel-object placements, the difference's sign and a
    two-sided Fisher test, PAPER_DRAWS times per replicate."""
    from scipy.stats import fisher_exact

    rng = np.random.default_rng(seed)
    cell = min(PAPER_CELL, len(outcomes(replicates[0]["M0"], novel)))
    out = {}
    for name in methods:
        if name == REFERENCE or REFERENCE not in methods:
            continue
        same_sign = significant = draws = 0
        for r in replicates:
            a = outcomes(final_models(r)[name], novel)
            b = outcomes(final_models(r)[REFERENCE], novel)
            powered = np.sign(a.mean() - b.mean())
            for _ in range(PAPER_DRAWS):
                sa = int(rng.choice(a, cell, replace=False).sum())
                sb = int(rng.choice(b, cell, replace=False).sum())
                same_sign += int(np.sign(sa - sb) == powered)
                significant += int(fisher_exact([[sa, cell - sa], [sb, cell - sb]])[1] < 0.05)
                draws += 1
        out[name] = {"cell": cell, "draws": draws, "same_sign_as_powered": round(same_sign / draws, 3),
                     "significant_at_0.05": round(significant / draws, 3)}
    return out


def aggregate_baselines(replicates: list[dict], novel: list[str]) -> dict:
    """Per baseline over the replicates that all have it: the mean novel rate and the difference from M0
    (placements resampled jointly, McNemar stratified by replicate; t interval across seeds)."""
    names = [n for n in replicates[0]["baselines"] if all(n in r["baselines"] for r in replicates)]
    out = {}
    for name in names:
        mine = np.stack([outcomes(r["baselines"][name], novel) for r in replicates])
        m0 = np.stack([outcomes(r["M0"], novel) for r in replicates])
        out[name] = {"novel_mean": mean_interval(list(mine.mean(axis=1))), "vs_M0": paired_difference(mine, m0),
                     "vs_M0_seeds": mean_interval(list(mine.mean(axis=1) - m0.mean(axis=1)), (-1.0, 1.0))}
    return out
