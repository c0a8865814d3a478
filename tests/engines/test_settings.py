"""What the in-process robot is built with: a graph file's node parameters (its files', then its inline ones), and
a clear refusal for a graph without a simulated robot."""

from __future__ import annotations

from pathlib import Path

import pytest

from cassl.cli import main
from cassl.engines.launch import robot_parameters
from cassl.launch.experiment import graph_path
from cassl.launch.graph import NodeSpec

CONFIG = Path(__file__).resolve().parents[2] / "config"


def test_a_nodes_parameters_are_its_files_then_its_inline_ones(tmp_path):
    common, own = tmp_path / "common.yaml", tmp_path / "own.yaml"
    common.write_text("/**:\n  ros__parameters: {a: 1, b: 2}\n")
    own.write_text("planner:\n  ros__parameters: {b: 3, c: 4}\nother:\n  ros__parameters: {d: 5}\n")
    spec = NodeSpec(name="planner", node="planner", params=(common, own), parameters={"c": 6})
    assert spec.parameter_values() == {"a": 1, "b": 3, "c": 6}


def test_the_sim_graphs_robot_follows_its_nodes_settings():
    target, parameters = robot_parameters(graph_path("cassl"))
    assert target == "cassl_sim.robot:SimRobot"
    assert parameters["sim_world"]["kinematic_free_space"] is True and parameters["sim_world"]["camera_rate"] == 2.0
    assert parameters["planner"]["velocity_scale"] == 1.0 and parameters["planner"]["planner"] == "EST"
    assert parameters["perception"]["background_frames"] == 5


def test_a_real_robots_graph_is_refused_in_one_line(tmp_path, capsys):
    code = main(["collect", "--profile", "smoke", "--engine", "local", "--graph", "fetch",
                 "--run-dir", str(tmp_path / "run")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "runs simulated robots" in err[0], err
    assert not (tmp_path / "run").exists()  # refused before the folder was claimed


@pytest.mark.parametrize("workers", ["0", "x"])
def test_a_bad_worker_count_is_refused_in_one_line(workers, capsys):
    assert main(["collect", "--profile", "smoke", "--engine", "local", "--workers", workers]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--workers" in err[0], err
