"""Evaluate a policy checkpoint on the profile's evaluation sets (greedy grasps) through the node graph.

Every set of the profile's `evaluation` (e.g. Set B, novel objects) with its trials per object and
placement; writes RUN_DIR/evaluation.json (success rate per set) beside the bags, resumable like
`cassl run`. Exit code: the launcher's (0 when finished); 2 for an unreadable checkpoint.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from cassl.engines.launch import run_task
from cassl.experiment.profile import load_profile
from cassl.launch.experiment import add_graph_arguments
from cassl_base.errors import ConfigError
from cassl_learner.checkpoints import CheckpointError, load_checkpoint


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("checkpoint", type=Path, help="a policy checkpoint (e.g. runs/quick/checkpoints/stage_6.pt)")
    add_graph_arguments(parser, "runs/PROFILE-evaluate-CHECKPOINT")


def run(args: argparse.Namespace) -> int:
    try:
        load_checkpoint(args.checkpoint)  # unreadable: exit 2 here, not inside the graph
    except (CheckpointError, OSError) as exc:
        raise ConfigError(str(exc)) from None
    profile = load_profile(args.profile)
    run_dir = args.run_dir or Path("runs") / f"{profile.name}-evaluate-{args.checkpoint.stem}"
    return run_task(args, profile, run_dir, {"task": "evaluate", "checkpoint": str(args.checkpoint.resolve())})
