"""The experiment commands' --robots default: one simulated robot per core (at most four), one for a real robot's
graph or a graph split across hosts; a number given is kept."""
import argparse

import pytest

from cassl.launch import experiment
from cassl.launch.experiment import MAX_DEFAULT_ROBOTS, add_graph_arguments, resolve_robots


def _args(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_graph_arguments(parser, "runs/X")
    return parser.parse_args(list(argv))


@pytest.mark.parametrize("cores, robots", [(1, 1), (2, 2), (3, 3), (4, 4), (16, MAX_DEFAULT_ROBOTS)])
def test_the_simulated_graph_gets_a_robot_per_core_at_most_four(monkeypatch, cores, robots):
    monkeypatch.setattr(experiment.os, "cpu_count", lambda: cores)
    assert resolve_robots(_args()) == robots


def test_a_real_robot_a_split_graph_and_a_given_number(monkeypatch):
    monkeypatch.setattr(experiment.os, "cpu_count", lambda: 8)
    assert resolve_robots(_args("--graph", "fetch")) == 1
    assert resolve_robots(_args("--skip-nodes", "sim_world")) == 1
    assert resolve_robots(_args("--address", "10.0.0.1", "--peers", "10.0.0.2")) == 1
    assert resolve_robots(_args("--robots", "3")) == 3
