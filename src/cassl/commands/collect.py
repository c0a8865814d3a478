"""Collect a profile's quasi-random batch (its Saltelli design, step 1 of CASSL) through the node graph.

The trials go to RUN_DIR/bags like `cassl run`'s (resumable the same way); `cassl analyze` gives their
sensitivity indices and curriculum, `cassl train` a policy. Exit code: the launcher's (0 when finished).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from cassl.engines.launch import run_task
from cassl.experiment.profile import load_profile
from cassl.launch.experiment import add_graph_arguments


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_graph_arguments(parser, "runs/PROFILE-collect")


def run(args: argparse.Namespace) -> int:
    profile = load_profile(args.profile)
    return run_task(args, profile, args.run_dir or Path("runs") / f"{profile.name}-collect", {"task": "collect"})
