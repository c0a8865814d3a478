"""The real-robot graph (config/graphs/fetch.yaml) with the sim standing in for a Fetch's drivers: the sim with
its sim-only services off (no /sim/scene, no guarded_move of its own), so the orchestrator, the guarded_move
node and the sensed judge see only what a real robot offers, and the sim answers the placement step a
person answers on a real one. `cassl evaluate --graph` runs the smoke profile's Set B (10 greedy trials of
an untrained model) end to end, and the records say what happened."""

from __future__ import annotations

import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest
import torch
import yaml

pytest.importorskip("rclpy")

from rosbags.highlevel import AnyReader  # noqa: E402

from cassl.bag.typestore import cassl_typestore  # noqa: E402
from cassl.launch.experiment import GRAPHS  # noqa: E402
from cassl.launch.launcher import die_with_parent  # noqa: E402
from cassl.orchestrator.bags import closed_bags  # noqa: E402
from cassl.ros_env import claim_domain_id, ros_environment  # noqa: E402
from cassl_learner.checkpoints import save_checkpoint  # noqa: E402
from cassl_learner.controls import NAMES  # noqa: E402
from cassl_learner.network import NetworkConfig, PolicyNet  # noqa: E402
from cassl_learner.training import TrainConfig  # noqa: E402
from cassl_msgs.msg import GraspTrial  # noqa: E402

STANDING_IN = {"name": "sim_world", "node": "sim_world", "params": str(GRAPHS.parent / "sim.yaml"),
               "parameters": {"sim_services": False, "real_time_factor": 1.0, "camera_rate": 2.0,
                              "pause_between_goals": True}}  # real-time dynamics: a wrist force sensor's latency


def _fetch_graph_with_the_sim(folder: Path) -> Path:
    """fetch.yaml with its parameter files made absolute, and the sim's drivers added."""
    graph = yaml.safe_load((GRAPHS / "fetch.yaml").read_text())
    for node in graph["nodes"]:
        if "params" in node:
            node["params"] = str((GRAPHS / node["params"]).resolve())
    graph["nodes"].insert(1, STANDING_IN)
    path = folder / "fetch_with_sim.yaml"
    path.write_text(yaml.safe_dump(graph))
    return path


def test_the_fetch_graph_runs_trials_on_the_real_interfaces_only(tmp_path):
    torch.manual_seed(0)
    config = TrainConfig(NetworkConfig("compact", 32))
    checkpoint = tmp_path / "untrained.pt"
    save_checkpoint(checkpoint, PolicyNet(config.network, pretrained=False), config, "untrained", 0, NAMES)
    domain, lock = claim_domain_id()
    try:
        done = subprocess.run([sys.executable, "-m", "cassl.cli", "evaluate", str(checkpoint), "--profile", "smoke",
                               "--graph", str(_fetch_graph_with_the_sim(tmp_path)), "--run-dir", str(tmp_path / "run"),
                               "--domain-id", str(domain), "--robots", "1"],
                              env=ros_environment(domain, "LOCALHOST", tmp_path / "ros_logs"), capture_output=True,
                              text=True, timeout=600, start_new_session=True, preexec_fn=die_with_parent)
    finally:
        lock.close()
    assert done.returncode == 0, done.stdout[-4000:]
    assert "guarded_move up" in done.stdout
    with AnyReader(closed_bags(tmp_path / "run" / "bags"), default_typestore=cassl_typestore()) as reader:
        connections = [c for c in reader.connections if c.topic == "/cassl/trials"]
        records = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections)]
    assert len(records) == 10 and len({r.object_id for r in records}) == 10  # Set B: each object once
    errors = [r.failure_detail for r in records if r.outcome in (GraspTrial.OUTCOME_TIMEOUT, GraspTrial.OUTCOME_ERROR)]
    assert not errors, errors
    closed = [r for r in records if r.outcome in (GraspTrial.OUTCOME_SUCCESS, GraspTrial.OUTCOME_MISSED,
                                                  GraspTrial.OUTCOME_SLIPPED)]  # through guarded_move to the close
    assert closed, Counter(r.failure_detail for r in records)
    judged = [r for r in closed if r.outcome != GraspTrial.OUTCOME_MISSED]  # by the sensed judge, after the lift
    assert all(r.success or "object lost during lift: " in r.failure_detail for r in judged)
