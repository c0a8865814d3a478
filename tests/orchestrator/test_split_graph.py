"""The experiment graph split across two hosts, each a network namespace: the robot's (sim_world) and the
learner's (recorder, perception, planner, policy server, orchestrator), joined by DDS over one link."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

pytest.importorskip("rclpy")

from rosbags.highlevel import AnyReader  # noqa: E402

from cassl.bag.typestore import cassl_typestore  # noqa: E402
from cassl.experiment.objects import object_splits  # noqa: E402
from cassl.experiment.plan import SENSITIVITY, experiment_plan  # noqa: E402
from cassl.experiment.profile import load_profile  # noqa: E402
from cassl.launch.netns import NetnsHosts, available  # noqa: E402
from cassl.orchestrator.bags import closed_bags  # noqa: E402
from cassl.ros_env import claim_domain_id, ros_environment  # noqa: E402

PROFILES = Path(__file__).resolve().parents[2] / "config" / "profiles"
REASON = available()


@pytest.mark.skipif(REASON is not None, reason=f"no network namespaces here: {REASON}")
def test_a_batch_collected_across_two_hosts_records_every_planned_trial_once(tmp_path):
    profile = yaml.safe_load((PROFILES / "tiny.yaml").read_text())
    profile.update(name="split", sensitivity={"sobol_n": 2, "source": "trials"})  # 28 trials
    (tmp_path / "split.yaml").write_text(yaml.safe_dump(profile))
    domain, lock = claim_domain_id()
    env = ros_environment(domain, "LOCALHOST", tmp_path / "ros_logs")
    side = ["--domain-id", str(domain)]
    try:
        with NetnsHosts(2, domain, f"t{os.getpid()}") as hosts:
            robot_ip, learner_ip = hosts.addresses
            robot = subprocess.Popen(hosts.command(0, [
                sys.executable, "-m", "cassl.cli", "launch", str(PROFILES.parent / "graphs" / "cassl.yaml"),
                "--nodes", "sim_world", "--address", robot_ip, "--peers", learner_ip, "--run-dir",
                str(tmp_path / "robot"), *side]), env=env, stdout=(tmp_path / "robot.log").open("w"),
                stderr=subprocess.STDOUT, start_new_session=True)
            try:
                learner = subprocess.run(hosts.command(1, [
                    sys.executable, "-m", "cassl.cli", "collect", "--profile", str(tmp_path / "split.yaml"),
                    "--skip-nodes", "sim_world", "--address", learner_ip, "--peers", robot_ip, "--run-dir",
                    str(tmp_path / "learner"), *side]), env=env, capture_output=True, text=True, timeout=400)
            finally:
                os.killpg(robot.pid, signal.SIGINT)
                robot_code = robot.wait(30)
    finally:
        lock.close()
    assert learner.returncode == 0, learner.stdout[-3000:] + learner.stderr[-2000:]
    assert robot_code == 0, (tmp_path / "robot.log").read_text()[-3000:]
    assert "nodes recorder, perception, planner, policy_server, orchestrator on 10.231." in learner.stdout
    assert "[sim_world]" not in learner.stdout and "started sim_world" in (tmp_path / "robot.log").read_text()
    plan = [t for t in experiment_plan(load_profile(tmp_path / "split.yaml"), object_splits) if t.phase == SENSITIVITY]
    with AnyReader(closed_bags(tmp_path / "learner" / "bags"), default_typestore=cassl_typestore()) as reader:
        connections = [c for c in reader.connections if c.topic == "/cassl/trials"]
        records = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections)]
    assert sorted(r.trial_id for r in records) == [t.trial_id for t in plan]  # every planned trial, once
    assert any(r.success for r in records) and not all(r.success for r in records)  # the sim grasped through the link
