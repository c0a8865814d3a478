"""Run (or resume) the whole CASSL experiment, Algorithm 1, through the multi-process node graph.

Launches config/graphs/cassl.yaml (the sim; --graph fetch: a real Fetch, docs/real_robot.md) with the
profile and run folder set on the orchestrator. The run folder
gets bags/ (every trial record), indices.json, curriculum.json, checkpoints/stage_K.pt, evaluation.json,
logs/ and the nodes' params/. Running the same command again after a kill resumes: the plan is fixed by
the profile, the trials already done are read back from the bags and finished checkpoints are reused.
The sim, perception, planner and policy nodes are respawned when they crash (the graph file's `respawn`);
when the recorder or the orchestrator is killed, the whole graph is launched again, which resumes the same
way (at most 5 times in 10 minutes). When it finishes, it writes RUN_DIR/report/
(`cassl report`: tables and plots). Exit code: the launcher's (0 when it finished).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from cassl.engines.launch import run_task
from cassl.experiment.profile import load_profile
from cassl.launch.experiment import add_graph_arguments


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_graph_arguments(parser, "runs/PROFILE")


def run(args: argparse.Namespace) -> int:
    profile = load_profile(args.profile)
    return run_task(args, profile, args.run_dir or Path("runs") / profile.name, {"task": "experiment"})
