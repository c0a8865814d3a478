"""A graph split across hosts: which of the graph's nodes this host runs, and the addresses that join the hosts.

Every host launches the same graph file (and, for the experiment, the same command) and keeps only its own
nodes: `--nodes sim_world` on the robot's host, `--skip-nodes sim_world` on the learner's. A node is named by
its graph name (`sim_world_1`) or by its registered node (`sim_world`: every robot's). `--address` is this
host's address on the link between the hosts and `--peers` the other hosts' addresses: DDS then discovers
the peers and this host's own nodes by unicast to those addresses (and one multicast announcement on that
interface), sends through that interface alone, and keeps shared memory for the nodes on this host
(cassl.ros_env.HostLink).
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from cassl.launch import tls
from cassl.launch.graph import Graph
from cassl.ros_env import HostLink
from cassl_base.errors import ConfigError


def add_split_arguments(parser: argparse.ArgumentParser) -> None:
    """The options that choose this host's part of the graph and its link to the other hosts."""
    parser.add_argument("--nodes", type=names, help="run only these nodes of the graph (comma-separated graph names "
                                                     "or registered nodes): this host's part of a split graph")
    parser.add_argument("--skip-nodes", type=names, help="run every node of the graph but these (they run on "
                                                          "another host)")
    parser.add_argument("--address", help="this host's IPv4 address on the link to the other hosts of a split graph "
                                          "(needs --peers)")
    parser.add_argument("--peers", type=names,
                        help="the other hosts' IPv4 addresses, comma-separated (needs --address)")
    parser.add_argument("--tls", type=Path, help="this host's credentials folder (`cassl certs`): the link runs over "
                                               "TCP with TLS instead of UDP")


def names(text: str) -> list[str]:
    items = [n.strip() for n in text.split(",") if n.strip()]
    if not items:
        raise argparse.ArgumentTypeError("expected a comma-separated list")
    return items


def host_part(graph: Graph, nodes: list[str] | None, skip: list[str] | None) -> Graph:
    """The nodes of `graph` this host runs: those `nodes` names (all when None), less those `skip` names."""
    if nodes and skip:
        raise ConfigError("--nodes and --skip-nodes: give one of them")
    wanted = nodes or skip
    if not wanted:
        return graph
    known = {n.name for n in graph.nodes} | {n.node for n in graph.nodes}
    unknown = [name for name in wanted if name not in known]
    if unknown:
        raise ConfigError(f"{graph.path}: no node {', '.join(unknown)} in the graph (its nodes: "
                          f"{', '.join(n.name for n in graph.nodes)})")
    chosen = tuple(n for n in graph.nodes if (n.name in wanted or n.node in wanted) == bool(nodes))
    if not chosen:
        raise ConfigError(f"{graph.path}: --skip-nodes {','.join(skip)} leaves no node to run")
    return dataclasses.replace(graph, nodes=chosen)


def host_link(args: argparse.Namespace) -> HostLink | None:
    """The link to the other hosts given by --address, --peers and --tls (None on one host)."""
    if (args.address is None) != (args.peers is None):
        raise ConfigError("--address and --peers go together: this host's address and the other hosts'")
    if args.tls is not None and args.address is None:
        raise ConfigError("--tls secures the link between hosts: give --address and --peers too")
    if args.address is None:
        return None
    return HostLink.checked(args.address, args.peers, None if args.tls is None else tls.check_credentials(args.tls))


def this_host(graph: Graph, args: argparse.Namespace, domain: int, run_dir: Path) -> tuple[Graph, HostLink | None]:
    """This host's part of `graph` and its link; on a TLS link each node gets its profile (under run_dir/dds)."""
    part, link = host_part(graph, args.nodes, args.skip_nodes), host_link(args)
    if link is not None and link.tls is not None:
        part = tls.with_profiles(graph, part, link.address, link.peers, link.tls, domain, run_dir / "dds")
    return part, link
