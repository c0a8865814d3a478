"""The experiment graph launched for a profile into a run folder, as `cassl run`, `collect`, `evaluate` and
`study` do: the options they share, the graph file with the profile's and the run's settings on its nodes
(robots, viewer, this host's part of a split graph), the run folder's identity checked before anything is
launched (RUN_DIR/run.json, cassl.orchestrator.identity), a new bag per launch, the graph launched again after a
required node was killed (at most RESPAWN_LIMIT times in RESPAWN_WINDOW), and the report when it ends."""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
from pathlib import Path

from cassl.cli import domain_id, integer
from cassl.experiment.profile import PROFILE_DIR, Profile
from cassl.launch.graph import LOG_LEVELS, NodeSpec, load_graph, with_log_level
from cassl.launch.launcher import CRASHED, RESPAWN_LIMIT, RESPAWN_WINDOW, Launcher, recent_crashes
from cassl.launch.robots import robot_count, robot_namespaces, with_robots
from cassl.launch.split import add_split_arguments, this_host
from cassl.orchestrator.tasks import Task
from cassl.recorder.node import unique_bag_path
from cassl.report.writer import write_report
from cassl.ros_env import claim_domain_id, ros_environment
from cassl_base.errors import ConfigError

GRAPHS = PROFILE_DIR.parent / "graphs"  # cassl.yaml: the simulated robots; fetch.yaml: a real Fetch
VIEWER = NodeSpec(name="viewer", node="viewer", params=(PROFILE_DIR.parent / "viewer.yaml",), required=False)
VIEW_PORT = 8765
RELAUNCH_LIMIT = RESPAWN_LIMIT
view_port = integer(0, 65535, what="a TCP port 0..65535 (0: a free one)")  # a --view argument
MAX_DEFAULT_ROBOTS = 4  # the default --robots of a simulated graph: one per core, at most this many
ENGINES = ("graph", "local", "ray")  # the node graph, in-process workers, a Ray cluster's (cassl.engines)


def add_graph_arguments(parser: argparse.ArgumentParser, default_run_dir: str) -> None:
    """The options every command that runs the experiment graph takes."""
    parser.add_argument("--profile", default="quick",
                        help="profile name (config/profiles/) or YAML path (default quick)")
    parser.add_argument("--graph", default="cassl",
                        help="graph name (config/graphs/: cassl, the sim; fetch, a real Fetch) or YAML path "
                             "(default cassl)")
    parser.add_argument("--run-dir", type=Path, help=f"run folder, created or resumed (default {default_run_dir})")
    parser.add_argument("--domain-id", type=domain_id,
                        help="ROS_DOMAIN_ID, 0..232 (default: a free one on this machine)")
    parser.add_argument("--stop-timeout", type=float, default=10.0, help="seconds a node gets to stop on SIGINT")
    parser.add_argument("--log-level", choices=LOG_LEVELS, help="every node's log level (default: info)")
    parser.add_argument("--robots", type=robot_count,
                        help="simulated robots, each under /robot_i with its own perception and planner (default: "
                             f"one per core, at most {MAX_DEFAULT_ROBOTS}, for the simulated graph; 1 for a real "
                             "robot's graph or a graph split across hosts)")
    parser.add_argument("--view", type=view_port, nargs="?", const=VIEW_PORT, metavar="PORT",
                        help=f"serve the running graph to Foxglove on ws://127.0.0.1:PORT ({VIEW_PORT} when no PORT "
                             "is given; default: no viewer)")
    parser.add_argument("--engine", choices=ENGINES, default="graph",
                        help="graph: the node graph (a real robot's way, the default of run, collect and evaluate); "
                             "local: in-process simulated robots without ROS, one worker process per core (the "
                             "default of study); ray: the same on a Ray cluster (--ray-address); the same trials "
                             "whichever engine")
    parser.add_argument("--workers", type=integer(1, 256, what="a worker count 1..256"),
                        help="workers of --engine local, or the CPUs of the Ray head --engine ray starts when given "
                             "no --ray-address (default: one per core)")
    parser.add_argument("--ray-address", metavar="ADDRESS",
                        help="the Ray cluster of --engine ray (as `ray start` prints it; default: a head of this "
                             "command's own on 127.0.0.1, stopped at the end)")
    add_split_arguments(parser)


def resolve_robots(args: argparse.Namespace) -> int:
    """args.robots, its default filled in: one robot per core (at most MAX_DEFAULT_ROBOTS) where the graph simulates
    its robots on this host alone, else 1 (a real robot's drivers are one robot; hosts of a split graph must agree).
    The trials are the same whatever the count."""
    if args.robots is None:
        simulated = any(n.node == "sim_world" for n in load_graph(graph_path(args.graph)).nodes)
        split = args.address is not None or args.nodes or args.skip_nodes
        args.robots = min(MAX_DEFAULT_ROBOTS, os.cpu_count() or 1) if simulated and not split else 1
    return args.robots


def graph_path(name_or_path: str) -> Path:
    """config/graphs/NAME.yaml, or the YAML file given."""
    path = Path(name_or_path) if Path(name_or_path).suffix else GRAPHS / f"{name_or_path}.yaml"
    if not path.is_file():
        known = ", ".join(sorted(p.stem for p in GRAPHS.glob("*.yaml")))
        raise ConfigError(f"graph {name_or_path!r} not found (known: {known}, or a YAML path)")
    return path


def check_run_folder(args: argparse.Namespace, profile: Profile, run_dir: Path, orchestrator: dict) -> Task:
    """The orchestrator's task over `run_dir`, its identity claimed (written when new): ConfigError, before
    anything is launched, when the folder holds another run. Says when the folder's plan grew."""
    task = Task(orchestrator["task"], profile, run_dir.resolve(), run_dir.resolve() / "bags",
                checkpoint=Path(orchestrator["checkpoint"]) if "checkpoint" in orchestrator else None,
                study_methods=tuple(orchestrator.get("study_methods", ())),
                study_seeds=tuple(orchestrator.get("study_seeds", ())))
    identity = task.claim()
    if task.grown_from is not None:
        print(f"[{args.command}] run folder {run_dir}: the plan of {task.grown_from.describe()} grows into "
              f"{identity.describe()}", flush=True)
    return task


def run_graph(args: argparse.Namespace, profile: Profile, run_dir: Path, orchestrator: dict) -> int:
    """Launch the experiment graph for `profile` into `run_dir`, with the orchestrator's task (and more)."""
    resolve_robots(args)
    run_dir = run_dir.resolve()
    session = check_run_folder(args, profile, run_dir, orchestrator).session
    lock = None
    domain = args.domain_id
    if domain is None and args.address is not None:
        raise ConfigError("a graph split across hosts (--address, --peers) needs --domain-id, the same on every host")
    if domain is None:
        domain, lock = claim_domain_id()
    crashes: list[float] = []
    try:
        while True:
            code = _launch(args, profile, run_dir, orchestrator, domain, session)
            crashes = recent_crashes(crashes)
            if code != CRASHED or len(crashes) > RELAUNCH_LIMIT:
                break
            print(f"[{args.command}] a required node was killed: launching the graph again to resume "
                  f"({len(crashes)} of at most {RELAUNCH_LIMIT} in {RESPAWN_WINDOW / 60:g} min)", flush=True)
    finally:
        if lock is not None:
            lock.close()
    if code == 0:
        try:
            write_report(run_dir)
        except ConfigError as exc:  # stopped before anything was reportable (e.g. Ctrl-C early in a study)
            print(f"warning: no report: {exc}", file=sys.stderr)
    return code


def _launch(args: argparse.Namespace, profile: Profile, run_dir: Path, orchestrator: dict, domain: int,
            session: str) -> int:
    """One launch of the graph, recording into a new bag; the launcher's exit code."""
    profile_arg = str(Path(args.profile).resolve()) if Path(args.profile).suffix else args.profile
    bag = unique_bag_path(run_dir / "bags", "run").name
    settings = {
        "recorder": {"bag_name": bag},
        "policy_server": {"n_patches": profile.n_patches, "epsilon_post": profile.epsilon_post,
                          "epsilon_pre": profile.epsilon_pre},
        "orchestrator": {"run_dir": str(run_dir), "profile": profile_arg, "current_bag": bag,
                         "robots": robot_namespaces(args.robots), **orchestrator},
    }
    chosen = load_graph(graph_path(args.graph))
    if profile.view == "none":  # nothing for viewers: not the robot model's transforms either
        chosen = dataclasses.replace(chosen, nodes=tuple(n for n in chosen.nodes if n.node != "robot_state"))
    if args.view is not None:
        viewer = dataclasses.replace(VIEWER, parameters={"port": args.view})
        chosen = dataclasses.replace(chosen, nodes=(*chosen.nodes, viewer))
    full = with_log_level(with_robots(chosen, args.robots), args.log_level)
    graph, link = this_host(full, args, domain, run_dir)
    nodes = tuple(dataclasses.replace(n, parameters={**n.parameters, **settings.get(n.node, {})})
                  for n in graph.nodes)
    graph = dataclasses.replace(graph, nodes=nodes)
    print(f"[{args.command}] profile {profile.name}, task {orchestrator['task']}, run folder {run_dir}, session "
          f"{session}, bag bags/{bag}, {args.robots} robot{'s' if args.robots > 1 else ''}, ROS_DOMAIN_ID {domain}"
          + (f", nodes {', '.join(n.name for n in graph.nodes)} on {args.address} (peers {', '.join(args.peers)}"
             f"{', TLS' if args.tls else ''})" if args.address else ""), flush=True)
    env = ros_environment(domain, None, run_dir / "logs", link=link)
    return Launcher(graph, env, run_dir, args.stop_timeout).run()
