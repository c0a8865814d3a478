"""Several robots in one graph: the robot's nodes once per robot, each under its own namespace `/robot_i`.

A robot is the nodes that belong to one arm, hand and camera (ROBOT_NODES: the sim's drivers, perception,
planner and, on a real arm, guarded_move); the rest (recorder, policy server, orchestrator) is shared. With
one robot the graph is left as it is, in the root namespace, as on a real Fetch. The recorder's (and the
viewer's) robot topics are taken once per robot, under each namespace.
"""

from __future__ import annotations

import dataclasses

import yaml

from cassl.cli import integer
from cassl.launch.graph import Graph, NodeSpec

ROBOT_NODES = ("sim_world", "perception", "planner", "guarded_move", "robot_state")  # the nodes of one robot
RECORDING = ("recorder", "viewer")  # nodes that take the robots' topics, once per robot


robot_count = integer(1, 16, what="a number of robots, 1..16")  # a --robots argument


def robot_namespaces(n: int) -> list[str]:
    """The namespaces of n robots: [""] for one (the root namespace), else /robot_0 ... /robot_{n-1}."""
    if n < 1:
        raise ValueError(f"the number of robots must be >= 1, got {n}")
    return [""] if n == 1 else [f"/robot_{i}" for i in range(n)]


def _recorded(spec: NodeSpec) -> tuple[list[str], list[str], list[str]]:
    """A recording node's topics, types and latched topics: its parameter files, then its inline parameters."""
    values = {"topics": [], "types": [], "latched_topics": []}
    for path in spec.params:
        found = next(iter((yaml.safe_load(path.read_text()) or {}).values()), {}).get("ros__parameters", {})
        values.update({k: found[k] for k in values if k in found})
    values.update({k: spec.parameters[k] for k in values if k in spec.parameters})
    return list(values["topics"]), list(values["types"]), list(values["latched_topics"])


def with_robots(graph: Graph, n: int) -> Graph:
    """The graph with its robot nodes repeated for n robots (unchanged for one)."""
    namespaces = robot_namespaces(n)
    if n == 1:
        return graph
    nodes: list[NodeSpec] = []
    for spec in graph.nodes:
        if spec.node in ROBOT_NODES:
            nodes += [dataclasses.replace(spec, name=f"{spec.name}_{i}", namespace=ns)
                      for i, ns in enumerate(namespaces)]
            continue
        if spec.node in RECORDING:
            topics, types, latched = _recorded(spec)
            shared = [(t, ty) for t, ty in zip(topics, types) if t.startswith("/cassl/") or t.startswith("/policy/")]
            per_robot = [(f"{ns}{t}", ty) for ns in namespaces for t, ty in zip(topics, types)
                         if (t, ty) not in shared]
            both = shared + per_robot
            latched = [t for t in latched if t in dict(shared)] + [f"{ns}{t}" for ns in namespaces for t in latched
                                                                   if t not in dict(shared)]
            spec = dataclasses.replace(spec, parameters={**spec.parameters, "topics": [t for t, _ in both],
                                                         "types": [ty for _, ty in both],
                                                         "latched_topics": latched or [""]})
        nodes.append(spec)
    return dataclasses.replace(graph, nodes=tuple(nodes))
