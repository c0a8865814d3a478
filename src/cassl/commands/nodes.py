"""List the nodes registered in the `cassl.nodes` entry-point group, with the class each one runs."""

from __future__ import annotations

import argparse

from cassl.node_registry import node_names, node_target


def add_arguments(parser: argparse.ArgumentParser) -> None:
    del parser


def run(args: argparse.Namespace) -> int:
    del args
    for name in node_names():
        print(f"{name:24s} {node_target(name)}")
    return 0
