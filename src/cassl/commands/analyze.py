"""Sensitivity indices and curriculum from the trial records in bags: `cassl analyze BAGS... [--out FILE]`.

Takes the trials of phase GraspTrial.PHASE_SENSITIVITY with a design row (GraspTrial.design_row) from /cassl/trials,
puts their outcomes in design order (not labelled or missing rows count as NaN: their base samples are
dropped), runs SALib's Sobol analysis (S1, ST, S2 with 95% bootstrap half-widths) and ranks the controls
by Eqn. 2. With --source surrogate (--surrogate) it also fits a logistic surrogate to the same trials,
analyses its predicted success over a dense design, prints both side by side and ranks by the surrogate's
indices. The JSON written by --out holds the indices the curriculum came from (readable by `cassl
curriculum --indices`), the curriculum steps and what was analysed.

When the bags lie in a run folder (RUN/bags/NAME, with the launcher's RUN/params/orchestrator.yaml), the
defaults are the run's: its profile's seed, sobol_n and sensitivity source and its session, as Algorithm 1
used them, so that the indices and the order are the run's indices.json and curriculum.json (unless the
profile fixed the order). Options given override them.
"""

from __future__ import annotations

import argparse
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import yaml

from cassl.bag.trials import load_trials
from cassl_base.codes import Phase
from cassl_base.errors import ConfigError
from cassl_learner.controls import NAMES

if TYPE_CHECKING:  # the learner (torch, SALib) is imported when a command runs, not when the CLI starts
    from cassl.experiment.profile import Profile
    from cassl_learner.curriculum import Curriculum
    from cassl_learner.datasets import TrialRecord
    from cassl_learner.design import Design
    from cassl_learner.sensitivity import Indices

SOURCES = ("trials", "surrogate")
RUN_PARAMS = Path("params") / "orchestrator.yaml"  # written by the launcher into the run folder


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bags", type=Path, nargs="+", help="rosbag2 bags holding /cassl/trials")
    parser.add_argument("--out", type=Path, help="write the indices and curriculum to this JSON file")
    parser.add_argument("--session", help="analyse this session's trials (needed when the bags hold several; "
                                          "default: the run's)")
    parser.add_argument("--design-n", type=int, help="base samples N of the design (14N rows; default: the run "
                                                     "profile's sobol_n, else from the highest design row, rounded "
                                                     "up to a whole base sample)")
    parser.add_argument("--seed", type=int, help="bootstrap seed and the surrogate's dense design (default: the "
                                                 "run profile's, else 0)")
    parser.add_argument("--source", choices=SOURCES, help="indices to rank by: the trials', or those of a "
                                                          "logistic surrogate fitted to them (default: the run "
                                                          "profile's sensitivity.source, else trials)")
    parser.add_argument("--surrogate", dest="source", action="store_const", const="surrogate",
                        help="--source surrogate")
    parser.add_argument("--surrogate-n", type=int, help="base samples of the surrogate's dense design (default: "
                                                        "Algorithm 1's SURROGATE_N, 512)")


@dataclass(frozen=True)
class RunSettings:
    """The settings of the run whose folder holds the bags."""

    folder: Path
    session: str
    profile: Profile


def run_settings(bags: list[Path], session: str | None = None) -> RunSettings | None:
    """The run whose folder holds all the bags (RUN/bags/NAME, with RUN/params/orchestrator.yaml), else None.

    A study's folder (task study) is read as the replicate of `session` (seed_S/batch), by default its first
    seed's: the replicate's batch, analysed with its seed as the study did."""
    from cassl.experiment.profile import load_profile
    from cassl.experiment.study import BATCH, replicate_profile, session_name
    from cassl.orchestrator.identity import read_identity

    folders = {bag.resolve().parent.parent if bag.resolve().parent.name == "bags" else None for bag in bags}
    folder = folders.pop() if len(folders) == 1 else None
    if folder is None or not (folder / RUN_PARAMS).is_file():
        return None
    params = folder / RUN_PARAMS
    identity = read_identity(folder)
    try:
        values = next(iter(yaml.safe_load(params.read_text()).values()))["ros__parameters"]
        profile = load_profile(str(values["profile"]))
        if values.get("task") == "study":
            chosen = re.fullmatch(rf"seed_(\d+)/{BATCH}", session or "")
            seed = int(chosen.group(1)) if chosen else int(values.get("study_seeds", [0])[0])
            return RunSettings(folder, session_name(seed, BATCH), replicate_profile(profile, seed))
        # the session: RUN/run.json's; a folder of before it, its name when it ran
        session = identity.session if identity is not None else Path(values.get("run_dir", folder)).name
        return RunSettings(folder, session, profile)
    except (yaml.YAMLError, AttributeError, KeyError, StopIteration, TypeError):
        raise ConfigError(f"{params}: not the orchestrator's parameters with its profile") from None
    except ConfigError as e:
        raise ConfigError(f"{params}: {e}") from None


def sensitivity_trials(records: list[TrialRecord], session: str | None) -> list[TrialRecord]:
    """The design-point trials of the sensitivity batch, of one session."""
    trials = [r for r in records if r.phase == Phase.SENSITIVITY and r.design_row >= 0]
    if session is not None:
        trials = [r for r in trials if r.session == session]
    if not trials:
        raise ConfigError("no sensitivity trials (GraspTrial.PHASE_SENSITIVITY with a design row) in the bags"
                          + (f" for session {session!r}" if session is not None else ""))
    sessions = sorted({r.session for r in trials})
    if len(sessions) > 1:
        raise ConfigError(f"the bags hold sensitivity trials of sessions {', '.join(sessions)}: "
                          "choose one with --session")
    return trials


def trial_design(trials: list[TrialRecord], design_n: int | None) -> tuple[Design, np.ndarray]:
    """The design as the trials applied it (rows without a trial are NaN) and the outcome per row."""
    from cassl_learner.datasets import DatasetError, design_outcomes
    from cassl_learner.design import Design, rows_per_sample

    block = rows_per_sample()
    n = design_n if design_n is not None else math.ceil((max(r.design_row for r in trials) + 1) / block)
    if n < 2:
        raise ConfigError(f"a design needs at least 2 base samples ({2 * block} rows), got {n}")
    rows = n * block
    try:
        outcomes = design_outcomes(trials, rows)
    except DatasetError as e:
        raise ConfigError(str(e)) from None
    values = np.full((rows, len(NAMES)), np.nan)
    for r in trials:
        values[r.design_row] = r.values
    return Design(n=n, seed=-1, values=values), outcomes


def apply_run_settings(args: argparse.Namespace, settings: RunSettings | None) -> str | None:
    """Fill the options not given with the run's settings, else the plain defaults; a line naming those taken."""
    from cassl.experiment.algorithm import SURROGATE_N

    plain = {"seed": 0, "design_n": None, "source": "trials", "session": None, "surrogate_n": SURROGATE_N}
    run = {} if settings is None else {"seed": settings.profile.seed, "design_n": settings.profile.sobol_n,
                                       "source": settings.profile.sensitivity_source, "session": settings.session}
    taken = [key for key in run if getattr(args, key) is None]
    for key, value in {**plain, **run}.items():
        if getattr(args, key) is None:
            setattr(args, key, value)
    if not taken:
        return None
    fixed = " (its curriculum was the profile's fixed order)" if settings.profile.order else ""
    return (f"settings of run {settings.folder} (profile {settings.profile.name}): "
            + ", ".join(f"{key.replace('_', '-')} {run[key]}" for key in taken) + fixed)


def run(args: argparse.Namespace) -> int:
    from cassl_learner.curriculum import rank
    from cassl_learner.sensitivity import analyze, compare, surrogate_indices
    from cassl_learner.surrogates import fit

    settings = run_settings(args.bags, args.session)
    used = apply_run_settings(args, settings)
    kind = settings.profile.surrogate if settings else "additive"  # the run's surrogate, else the additive one
    if used:
        print(used)
    trials = sensitivity_trials(load_trials(args.bags), args.session)
    design, outcomes = trial_design(trials, args.design_n)
    labelled = outcomes[np.isfinite(outcomes)]
    try:
        indices = analyze(design, outcomes, seed=args.seed)
        surrogate = (surrogate_indices(fit(kind, design.values, outcomes), args.surrogate_n,
                                       args.seed)
                     if args.source == "surrogate" else None)
    except ValueError as e:  # SensitivityError (no variance, too few complete base samples), or no surrogate fit
        raise ConfigError(str(e)) from None
    print(f"{len(trials)} sensitivity trials of session {trials[0].session!r}: design of {design.n} base samples "
          f"({len(design)} rows), {len(labelled)} labelled, success rate {labelled.mean():.1%}")
    print(f"{indices.n} complete base samples" + (f", dropped {list(indices.dropped)}" if indices.dropped else ""))
    print(indices_table(indices, "trials"))
    chosen = indices
    if surrogate is not None:
        print(f"\nsurrogate (logistic on the bins, dense design of {args.surrogate_n} base samples):")
        print(indices_table(surrogate, "surrogate"))
        print("\n" + comparison_table(compare(indices, surrogate)))
        chosen = surrogate
    curriculum = rank(chosen)
    print(f"\ncurriculum from the {'surrogate' if surrogate is not None else 'trial'} indices (Eqn. 2):")
    print(curriculum.describe())
    if args.out:
        report = {"source": "surrogate" if surrogate is not None else "trials", **chosen.to_dict(),
                  "curriculum": curriculum_dict(curriculum), "session": trials[0].session,
                  "bags": [str(b) for b in args.bags], "design_n": design.n, "trials": len(trials),
                  "labelled": len(labelled), "success_rate": float(labelled.mean()), "seed": args.seed}
        if surrogate is not None:
            report.update(trial_indices=indices.to_dict(), comparison=compare(indices, surrogate))
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(report, indent=2) + "\n")
        print(f"wrote {args.out}")
    return 0


def indices_table(indices: Indices, title: str) -> str:
    """S1 and ST per control with their 95% half-widths, then S2 as an upper triangle."""
    lines = [f"{title:10s} {'S1':>16s} {'ST':>16s}   (± 95% bootstrap half-width)"]
    for i, name in enumerate(NAMES):
        lines.append(f"{name:10s} {indices.s1[i]:7.3f} ± {indices.s1_conf[i]:5.3f}  {indices.st[i]:7.3f} ± "
                     f"{indices.st_conf[i]:5.3f}")
    lines.append(f"{'S2':10s}" + "".join(f"{name:>15s}" for name in NAMES[1:]))
    for i, a in enumerate(NAMES[:-1]):
        cells = [" " * 15 if j <= i else f"{indices.s2[i, j]:7.3f} ± {indices.s2_conf[i, j]:5.3f}"
                 for j in range(1, len(NAMES))]
        lines.append(f"{a:10s}" + "".join(cells))
    return "\n".join(lines)


def comparison_table(rows: list[dict]) -> str:
    """S1 and ST from the trials and the surrogate, and whether their intervals overlap."""
    lines = [f"{'control':10s} {'S1 trials':>10s} {'S1 surr.':>10s} {'overlap':>8s} {'ST trials':>10s} "
             f"{'ST surr.':>10s} {'overlap':>8s}"]
    for r in rows:
        lines.append(f"{r['control']:10s} {r['S1_trials']:10.3f} {r['S1_surrogate']:10.3f} {str(r['S1_overlap']):>8s} "
                     f"{r['ST_trials']:10.3f} {r['ST_surrogate']:10.3f} {str(r['ST_overlap']):>8s}")
    return "\n".join(lines)


def curriculum_dict(curriculum: Curriculum) -> dict:
    return {"order": list(curriculum.order),
            "steps": [{"remaining": list(s.remaining), "chosen": list(s.chosen), "E": s.energy}
                      for s in curriculum.steps]}
