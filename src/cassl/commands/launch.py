"""Start the nodes a graph file names, each in its own process (or all in one with --single-process).

Sets ROS_DOMAIN_ID (--domain-id, else the graph's, else $ROS_DOMAIN_ID, else 0), keeps DDS discovery on
this machine (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless --discovery-range or the environment says
otherwise) and writes the nodes' logs under the run folder. Ctrl-C or SIGTERM stops the nodes in reverse
order and exits 0; a required node failing stops the rest and exits non-zero, naming it.
A graph split across hosts: each host launches the same file with its part of the nodes (--nodes,
--skip-nodes) and the link's addresses (--address, --peers; --tls for TLS); see cassl.launch.split.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from cassl.cli import domain_id, env_domain_id
from cassl.launch.graph import LOG_LEVELS, load_graph, with_log_level
from cassl.launch.launcher import Launcher, run_single_process
from cassl.launch.robots import robot_count, with_robots
from cassl.launch.split import add_split_arguments, this_host
from cassl.ros_env import ros_environment


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("graph", type=Path, help="graph YAML file (see config/graphs/)")
    parser.add_argument("--single-process", action="store_true", help="run every node in one executor")
    parser.add_argument("--domain-id", type=domain_id, help="ROS_DOMAIN_ID for the graph, 0..232")
    parser.add_argument("--discovery-range", choices=["LOCALHOST", "SUBNET", "SYSTEM_DEFAULT", "OFF"],
                        help="ROS_AUTOMATIC_DISCOVERY_RANGE (default LOCALHOST); SUBNET for a multi-host graph")
    parser.add_argument("--run-dir", type=Path, help="folder for logs and outputs (default runs/launch-TIME)")
    parser.add_argument("--stop-timeout", type=float, default=10.0, help="seconds a node gets to stop on SIGINT")
    parser.add_argument("--log-level", choices=LOG_LEVELS, help="every node's log level (default: info)")
    parser.add_argument("--robots", type=robot_count, default=1,
                        help="the graph's robot nodes once per robot, each under /robot_i (default 1; as `cassl run`)")
    add_split_arguments(parser)


def run(args: argparse.Namespace) -> int:
    full = with_log_level(with_robots(load_graph(args.graph), args.robots), args.log_level)
    run_dir = (args.run_dir or Path("runs") / time.strftime("launch-%Y%m%d-%H%M%S")).resolve()
    domain = args.domain_id if args.domain_id is not None else full.domain_id
    if domain is None:
        domain = env_domain_id()
    graph, link = this_host(full, args, domain, run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    env = ros_environment(domain, args.discovery_range, run_dir / "logs", link=link)
    if args.single_process:
        return run_single_process(graph, env, run_dir)
    return Launcher(graph, env, run_dir, args.stop_timeout).run()
