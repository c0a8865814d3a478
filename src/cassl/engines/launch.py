"""A task on an in-process engine, as `cassl run`, `collect`, `evaluate` and `study --engine local|ray` run it: the
run folder's identity claimed as for the graph, one new bag of trial records, the workers built with the graph
file's node parameters (and the profile's policy settings, as the graph's launch sets them), the report at the
end."""

from __future__ import annotations

import argparse
import os
import signal
import sys
from pathlib import Path

from cassl.engines.local import ROBOTS, LocalEngine, TrialBag
from cassl.engines.ray_cluster import RayEngine
from cassl.experiment.profile import Profile
from cassl.launch.experiment import check_run_folder, graph_path, run_graph
from cassl.launch.graph import load_graph
from cassl.recorder.node import unique_bag_path
from cassl.report.writer import write_report
from cassl_base.errors import ConfigError


def default_workers() -> int:
    """One worker per core."""
    return os.cpu_count() or 1


def robot_parameters(graph_file: Path) -> tuple[str, dict[str, dict]]:
    """The in-process robot of a graph ("module:Class") and its nodes' parameters, by node kind (sim_world,
    perception, ...)."""
    graph = load_graph(graph_file)
    parameters = {n.node: n.parameter_values() for n in graph.nodes}
    robot = next((kind for kind in ROBOTS if kind in parameters), None)
    if robot is None:
        raise ConfigError(f"the in-process engine runs simulated robots: graph {graph_file} has no "
                          f"{' or '.join(ROBOTS)} node")
    return ROBOTS[robot], parameters


def run_task(args: argparse.Namespace, profile: Profile, run_dir: Path, orchestrator: dict) -> int:
    """The orchestrator's task over `run_dir` on the engine `args.engine` picks; the exit code."""
    if args.engine in ("local", "ray"):
        return run_local(args, profile, run_dir, orchestrator)
    return run_graph(args, profile, run_dir, orchestrator)


def run_local(args: argparse.Namespace, profile: Profile, run_dir: Path, orchestrator: dict) -> int:
    """Run the orchestrator's task over `run_dir` on in-process workers (`args.workers` here, or a Ray cluster's
    with --engine ray); 0 when it finished."""
    run_dir = run_dir.resolve()
    target, parameters = robot_parameters(graph_path(args.graph))
    parameters["policy_server"] = {**parameters.get("policy_server", {}), "n_patches": profile.n_patches,
                                   "epsilon_post": profile.epsilon_post, "epsilon_pre": profile.epsilon_pre}
    task = check_run_folder(args, profile, run_dir, orchestrator)
    path = unique_bag_path(run_dir / "bags", "run")
    task.current_bag = path.name
    path.parent.mkdir(parents=True, exist_ok=True)
    workers = args.workers or default_workers()

    def say(text: str) -> None:
        print(f"[{args.command}] {text}", flush=True)

    where = (f"the Ray cluster at {args.ray_address}" if args.engine == "ray" and args.ray_address else
             f"{workers} {'Ray' if args.engine == 'ray' else 'in-process'} worker{'s' if workers > 1 else ''}")
    say(f"profile {profile.name}, task {task.name}, run folder {run_dir}, session {task.session}, bag "
        f"bags/{path.name}, {where}")
    signal.signal(signal.SIGINT, signal.default_int_handler)  # Ctrl-C: KeyboardInterrupt, even when started in the
    bag = TrialBag(path)                                      # background (which leaves SIGINT ignored)
    if args.engine == "ray":
        engine = RayEngine(args.ray_address, target, parameters, workers, bag, say)
    else:
        engine = LocalEngine(target, parameters, workers, bag, say)
    try:
        task.run(engine, say)
    except KeyboardInterrupt:
        say("interrupted: the same command resumes")
        return 130
    finally:
        engine.close()
        bag.close()
    try:
        write_report(run_dir)
    except ConfigError as exc:
        print(f"warning: no report: {exc}", file=sys.stderr)
    return 0
