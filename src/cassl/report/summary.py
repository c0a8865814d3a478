"""The numbers of a run's report (what report.json holds and the tables show), from its run folder."""

from __future__ import annotations

import math
import os
from collections import Counter
from functools import lru_cache
from pathlib import Path

from cassl.bag.typestore import cassl_typestore
from cassl.report.image_dependence import Choice, image_dependence
from cassl.report.run_folder import TIMES, RunFolder, Trial
from cassl_base.codes import Phase
from cassl_base.errors import ConfigError


@lru_cache(maxsize=None)
def constant_names(prefix: str) -> dict[int, str]:
    """GraspTrial's constants PREFIX_NAME by value, as lower-case names: {0: "success", ...}."""
    consts, _ = cassl_typestore().fielddefs["cassl_msgs/msg/GraspTrial"]
    return {value: name[len(prefix):].lower() for name, _, value in consts if name.startswith(prefix)}


def phase_name(phase: int) -> str:
    return constant_names("PHASE_").get(phase, f"phase {phase}")


def outcome_name(outcome: int) -> str:
    return constant_names("OUTCOME_").get(outcome, f"outcome {outcome}")


def build_summary(run: RunFolder, out: Path | None = None) -> dict:
    """Every number of the report, JSON-ready (non-finite values as None); `out` is where it is written."""
    trials = run.trials
    return {
        "run_dir": folder_name(run.path, out),
        "profile": run.profile,
        "sessions": sorted({t.session for t in trials}),
        "bags": [b.name for b in run.bags],
        "trials": len(trials),
        "outcomes": list(constant_names("OUTCOME_").values()),
        "phases": phase_counts(trials),
        "stages": stage_rows(trials, run.results.get("curriculum")),
        "sensitivity": sensitivity(run.results["indices"]) if "indices" in run.results else None,
        "curriculum": curriculum(run.results["curriculum"]) if "curriculum" in run.results else None,
        "evaluation": evaluation(run.results["evaluation"]) if "evaluation" in run.results else None,
        "image_dependence": evaluated_choices(trials),
        "timing": timing(trials),
        "missing": run.missing,
        "warnings": run.warnings,
    }


def folder_name(run_dir: Path, out: Path | None) -> str:
    """The run folder as a report written into `out` names it, never by an absolute path (the folder may move):
    its name when the report lies inside it (RUN/report, or `out` not given), else the path from `out` to it."""
    run_dir = run_dir.resolve()
    if out is None or out.resolve().is_relative_to(run_dir):
        return run_dir.name
    return os.path.relpath(run_dir, out.resolve())


def outcome_counts(trials: list[Trial]) -> dict[str, int]:
    """Trials per outcome name, every known outcome included (zeros too), then any unknown ones."""
    counts = Counter(outcome_name(t.outcome) for t in trials)
    return {**{name: 0 for name in constant_names("OUTCOME_").values()}, **counts}


def by_phase(trials: list[Trial]) -> list[tuple[str, list[Trial]]]:
    """(phase name, its trials) for each phase the trials have, in phase order."""
    return [(phase_name(p), [t for t in trials if t.phase == p]) for p in sorted({t.phase for t in trials})]


def phase_counts(trials: list[Trial]) -> list[dict]:
    return [{"phase": name, "trials": len(mine), "outcomes": outcome_counts(mine)} for name, mine in by_phase(trials)]


def stage_rows(trials: list[Trial], curriculum_json: dict | None) -> list[dict]:
    """Stage 0 (the sensitivity batch) and the curriculum stages: trials, success rate and outcomes.

    A stage's dimension is the one its trials record, else the curriculum's k-th control."""
    order = list(curriculum_json.get("order", [])) if curriculum_json else []
    learning = [t for t in trials if t.phase in (Phase.SENSITIVITY, Phase.CURRICULUM)]
    rows = []
    for stage in sorted({t.stage for t in learning}):
        mine = [t for t in learning if t.stage == stage]
        recorded = Counter(t.dimension for t in mine if t.dimension).most_common(1)
        if recorded:
            dimension = recorded[0][0]
        else:
            dimension = order[stage - 1] if 0 < stage <= len(order) else ""
        successes = sum(t.success for t in mine)
        rows.append({"stage": stage, "dimension": dimension, "trials": len(mine), "successes": successes,
                     "success_rate": successes / len(mine), "outcomes": outcome_counts(mine)})
    return rows


def sensitivity(indices_json: dict) -> dict:
    """S1 and ST with their half-widths per control, of each analysis in indices.json (trials, surrogate)."""
    from cassl_learner.controls import NAMES
    from cassl_learner.sensitivity import Indices

    analyses = {}
    for source in ("trials", "surrogate"):
        if source not in indices_json:
            continue
        try:
            indices = Indices.from_dict(indices_json[source])
        except ValueError as e:
            raise ConfigError(f"indices.json, {source}: {e}") from None
        half = {"S1_conf": indices.s1_conf, "ST_conf": indices.st_conf}
        analyses[source] = [{"dimension": name, "S1": finite(indices.s1[i]), "ST": finite(indices.st[i]),
                             **{k: finite(v[i]) if v is not None else None for k, v in half.items()}}
                            for i, name in enumerate(NAMES)]
    if not analyses:
        raise ConfigError("indices.json holds neither 'trials' nor 'surrogate' indices")
    return {"source": str(indices_json.get("source", next(iter(analyses)))),
            "design_rows": indices_json.get("design_rows"),
            "labelled": indices_json.get("labelled"),
            "success_rate": finite(indices_json.get("success_rate")), "indices": analyses}


def curriculum(curriculum_json: dict) -> dict:
    try:
        steps = [{"step": k, "chosen": list(s["chosen"]), "E": finite(s["E"]), "remaining": list(s["remaining"])}
                 for k, s in enumerate(curriculum_json["steps"], 1)]
        return {"order": list(curriculum_json["order"]), "fixed": bool(curriculum_json.get("fixed", False)),
                "steps": steps}
    except (KeyError, TypeError, ValueError) as e:
        raise ConfigError(f"curriculum.json: unexpected content ({e!r})") from None


def evaluation(evaluation_json: dict) -> list[dict]:
    """One row per model and evaluation set."""
    try:
        return [{"model": model, "set": name, "trials": int(e["trials"]), "successes": int(e["successes"]),
                 "success_rate": finite(e["success_rate"])}
                for model, sets in evaluation_json.items() for name, e in sets.items()]
    except (KeyError, TypeError, ValueError, AttributeError) as e:
        raise ConfigError(f"evaluation.json: unexpected content ({e!r})") from None


def evaluated_choices(trials: list[Trial]) -> list[dict]:
    """Image dependence (cassl.report.image_dependence) of each evaluated model's greedy choices, by model stage."""
    by_stage: dict[int, list[Choice]] = {}
    for t in trials:
        if t.phase == Phase.EVALUATION:
            by_stage.setdefault(t.stage, []).append(Choice(t.object_id, t.object_yaw, t.bins, t.box_size))
    return [{"model": f"M{stage}", **image_dependence(choices)} for stage, choices in sorted(by_stage.items())]


def timing(trials: list[Trial]) -> dict:
    """Mean seconds of each step of a trial per phase and over all, trials per minute at that mean total,
    and the wall-clock rate from the first trial's end to the last's (training pauses included)."""
    rows = []
    for name, mine in by_phase(trials) + [("all", trials)]:
        means = {step: sum(t.times[step] for t in mine) / len(mine) for step in TIMES}
        rows.append({"phase": name, "trials": len(mine), **means,
                     "trials_per_minute": 60 / means["total"] if means["total"] > 0 else None})
    stamps = sorted(t.recorded for t in trials)
    minutes = (stamps[-1] - stamps[0]) / 60
    return {"rows": rows, "wall_clock_minutes": minutes,
            "wall_clock_trials_per_minute": (len(trials) - 1) / minutes if minutes > 0 else None}


def finite(value) -> float | None:
    """value as a float, None when missing or not finite (JSON has no NaN)."""
    return float(value) if value is not None and math.isfinite(float(value)) else None
