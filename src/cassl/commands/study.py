"""Run (or resume) the study through the node graph: `cassl study --profile P --methods a,b --seeds 0,1,2`.

Every method (cassl.experiment.methods) of every replicate seed, sharing each replicate's batch and M0, all
evaluated on the profile's paired placement lists (cassl.experiment.study). One graph launch runs the whole
study; progress lines give the study's trials done and ETA. Running the same command again after a kill
resumes it (trials in the bags are not run again, finished trainings are reused). The study folder (default
runs/study-PROFILE) gets bags/, placements.json, study.json (the command, profile, methods, seeds, commit)
and seed_S/; at the end `cassl report STUDY_DIR` is written into STUDY_DIR/report/. Exit code: the
launcher's (0 when finished).
"""

from __future__ import annotations

import argparse
import subprocess
from pathlib import Path

from cassl.engines.launch import default_workers, run_task
from cassl.experiment.algorithm import write_json
from cassl.experiment.methods import METHODS, check_methods
from cassl.experiment.profile import PROFILE_DIR, load_profile
from cassl.launch.experiment import add_graph_arguments, check_run_folder, resolve_robots
from cassl_base.errors import ConfigError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_graph_arguments(parser, "runs/study-PROFILE")
    parser.set_defaults(profile="study", engine="local")
    parser.add_argument("--methods", default=",".join(METHODS),
                        help=f"comma-separated methods (default all: {','.join(METHODS)})")
    parser.add_argument("--seeds", default="0", help="comma-separated replicate seeds (default 0)")


def _seeds(text: str) -> tuple[int, ...]:
    parts = text.split(",")
    if not all(p.strip().isdigit() for p in parts) or len(set(parts)) != len(parts):
        raise ConfigError(f"--seeds takes distinct non-negative integers separated by commas, not '{text}'")
    return tuple(int(p) for p in parts)


def commit() -> str:
    """The checkout's commit (with -dirty when it has changes), or 'unknown'."""
    root = PROFILE_DIR.parents[1]
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                              check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + ("-dirty" if dirty else "")


def run(args: argparse.Namespace) -> int:
    try:
        methods = check_methods([m.strip() for m in args.methods.split(",")])
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    seeds = _seeds(args.seeds)
    profile = load_profile(args.profile)
    if profile.study is None:
        raise ConfigError(f"profile {profile.name} has no study section (config/profiles/study.yaml has one)")
    study_dir = (args.run_dir or Path("runs") / f"study-{profile.name}").resolve()
    resolve_robots(args)
    args.workers = args.workers or default_workers()
    orchestrator = {"task": "study", "study_methods": list(methods), "study_seeds": list(seeds)}
    check_run_folder(args, profile, study_dir, orchestrator)  # another run's folder: refused before study.json
    write_json(study_dir / "study.json", {
        "command": f"cassl study --profile {args.profile} --methods {','.join(methods)} "
                   f"--seeds {','.join(map(str, seeds))} --robots {args.robots}"
                   + ("" if args.graph == "cassl" else f" --graph {args.graph}")
                   + f" --engine {args.engine}" + (f" --workers {args.workers}" if args.engine != "graph" else "")
                   + (f" --ray-address {args.ray_address}" if args.engine == "ray" and args.ray_address else ""),
        "profile": profile.name, "methods": list(methods), "seeds": list(seeds), "commit": commit(),
        "robots": args.robots, "engine": args.engine,
    })
    return run_task(args, profile, study_dir, orchestrator)
