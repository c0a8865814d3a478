"""Nodes the launcher can start, by name, from the `cassl.nodes` entry-point group (see pyproject.toml)."""

from __future__ import annotations

import importlib
from importlib.metadata import entry_points

from cassl_base.errors import ConfigError

GROUP = "cassl.nodes"


def node_names() -> list[str]:
    """Names of every registered node."""
    return sorted(ep.name for ep in entry_points(group=GROUP))


def node_target(name: str) -> str:
    """The "module:Class" a node name stands for."""
    for ep in entry_points(group=GROUP):
        if ep.name == name:
            return ep.value
    raise ConfigError(f"unknown node '{name}'; known nodes: {', '.join(node_names())}")


def load_node_class(name: str) -> type:
    """Import and return the Node subclass registered as `name`."""
    module_name, _, attr = node_target(name).partition(":")
    return getattr(importlib.import_module(module_name), attr)
