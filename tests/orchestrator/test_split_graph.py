"""The experiment graph split across hosts, each a network namespace: the robot's (sim_world) and the
learner's (recorder, perception, planner, policy server, orchestrator), joined by DDS over one link, plain
(UDP) or with TLS; on the TLS link, strangers on a third host try to listen to the trial records."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest
import yaml

pytest.importorskip("rclpy")

from rosbags.highlevel import AnyReader  # noqa: E402

from cassl.bag.typestore import cassl_typestore  # noqa: E402
from cassl.experiment.objects import object_splits  # noqa: E402
from cassl.experiment.plan import experiment_plan  # noqa: E402
from cassl.experiment.profile import load_profile  # noqa: E402
from cassl.launch import tls  # noqa: E402
from cassl.launch.graph import load_graph  # noqa: E402
from cassl.launch.launcher import die_with_parent  # noqa: E402
from cassl.launch.netns import NetnsHosts, available  # noqa: E402
from cassl.orchestrator.bags import closed_bags  # noqa: E402
from cassl.ros_env import HostLink, claim_domain_id, ros_environment  # noqa: E402
from cassl_base.codes import Phase  # noqa: E402

CONFIG = Path(__file__).resolve().parents[2] / "config"
LISTENER = Path(__file__).with_name("trial_listener.py")
RECEIVED = re.compile(r"^received (\d+)$", re.MULTILINE)  # the listener's count line
REASON = available()
pytestmark = pytest.mark.skipif(REASON is not None, reason=f"no network namespaces here: {REASON}")


def _split_collect(tmp_path: Path, credentials: Path | None, strangers: dict) -> dict[str, int]:
    """Collect a 28-trial batch with sim_world on host 0 and the rest on host 1; the `strangers` (name: a function
    of the domain and the hosts' addresses giving its DDS environment) listen on host 2 meanwhile. Checks every
    planned trial is in the learner's bags once; returns how many records each stranger received."""
    profile = yaml.safe_load((CONFIG / "profiles" / "tiny.yaml").read_text())
    profile.update(name="split", sensitivity={"sobol_n": 2, "source": "trials"})
    (tmp_path / "split.yaml").write_text(yaml.safe_dump(profile))
    domain, lock = claim_domain_id()
    env = ros_environment(domain, "LOCALHOST", tmp_path / "ros_logs")
    secure = lambda host: [] if credentials is None else ["--tls", str(credentials / host)]  # noqa: E731
    try:
        with NetnsHosts(3, domain, f"t{os.getpid()}") as hosts:
            robot_ip, learner_ip, _ = hosts.addresses
            robot = subprocess.Popen(hosts.command(0, [
                sys.executable, "-m", "cassl.cli", "launch", str(CONFIG / "graphs" / "cassl.yaml"), "--nodes",
                "sim_world", "--address", robot_ip, "--peers", learner_ip, *secure("robot"), "--run-dir",
                str(tmp_path / "robot"), "--domain-id", str(domain)]), env=env,
                stdout=(tmp_path / "robot.log").open("w"), stderr=subprocess.STDOUT, start_new_session=True,
                preexec_fn=die_with_parent)
            listening = {name: subprocess.Popen(hosts.command(2, [sys.executable, str(LISTENER), "300"]),
                                                env={**env, **make(domain, hosts.addresses)}, text=True,
                                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                                start_new_session=True, preexec_fn=die_with_parent)
                         for name, make in strangers.items()}
            try:
                learner = subprocess.run(hosts.command(1, [
                    sys.executable, "-m", "cassl.cli", "collect", "--profile", str(tmp_path / "split.yaml"),
                    "--skip-nodes", "sim_world", "--address", learner_ip, "--peers", robot_ip, *secure("learner"),
                    "--run-dir", str(tmp_path / "learner"), "--domain-id", str(domain)]),
                    env=env, capture_output=True, text=True, timeout=400, start_new_session=True,
                    preexec_fn=die_with_parent)
            finally:
                for process in (robot, *listening.values()):
                    os.killpg(robot.pid, signal.SIGINT) if process is robot else process.send_signal(signal.SIGINT)
                robot_code = robot.wait(30)
                heard = {name: _printed(p) for name, p in listening.items()}
    finally:
        lock.close()
    assert learner.returncode == 0, learner.stdout[-3000:] + learner.stderr[-2000:]
    assert robot_code == 0, (tmp_path / "robot.log").read_text()[-3000:]
    assert "nodes recorder, robot_state, perception, planner, policy_server, orchestrator on 10.231." in \
        learner.stdout
    assert "[sim_world]" not in learner.stdout and "started sim_world" in (tmp_path / "robot.log").read_text()
    plan = [t for t in experiment_plan(load_profile(tmp_path / "split.yaml"), object_splits)
            if t.phase == Phase.SENSITIVITY]
    with AnyReader(closed_bags(tmp_path / "learner" / "bags"), default_typestore=cassl_typestore()) as reader:
        connections = [c for c in reader.connections if c.topic == "/cassl/trials"]
        records = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections)]
    assert sorted(r.trial_id for r in records) == [t.trial_id for t in plan]  # every planned trial, once
    details = Counter(r.failure_detail for r in records if not r.success)
    assert any(r.success for r in records) and not all(r.success for r in records), details  # grasped through the link
    counts = {name: RECEIVED.findall(text) for name, text in heard.items()}  # Fast DDS may log after the count
    return {name: int(found[-1]) if found else -1 for name, found in counts.items()}


def _printed(listener: subprocess.Popen) -> str:
    """What a SIGINTed listener printed; one still running 30 s later is killed (its count comes before its DDS
    teardown, which once hung in CI with the robot's host gone: "received 28" printed, the process not ended)."""
    try:
        return listener.communicate(timeout=30)[0]
    except subprocess.TimeoutExpired:
        listener.kill()
        return listener.communicate()[0]


def plain_udp(domain: int, addresses: list[str]) -> dict:
    """A stranger on host 2 that joins over UDP with the two hosts as its static peers."""
    return ros_environment(domain, None, None, base={}, link=HostLink(addresses[2], tuple(addresses[:2])))


def test_a_batch_collected_across_two_hosts_records_every_planned_trial_once(tmp_path):
    """On the plain link a stranger hears the trial records: nothing keeps it out (and the listener works)."""
    heard = _split_collect(tmp_path, None, {"plain_udp": plain_udp})
    assert heard["plain_udp"] > 0


def test_on_a_tls_link_the_batch_is_recorded_and_strangers_hear_no_trial(tmp_path):
    """The learner listens on nothing of the link; a stranger with a certificate of another CA that connects
    to every node port of both hosts, and one that joins over UDP with both hosts as static peers, hear no
    trial record. (The robot's listeners let the first one in: Fast DDS does not check clients.)"""
    credentials = tmp_path / "certs"
    tls.make_credentials(credentials, ["robot", "learner"], days=1)
    tls.make_credentials(tmp_path / "other", ["stranger"], days=1)
    nodes = len(load_graph(CONFIG / "graphs" / "cassl.yaml").nodes)

    def foreign_certificate(domain: int, addresses: list[str]) -> dict:
        ports = [(a, tls.node_port(domain, i)) for a in addresses[:2] for i in range(nodes)]
        xml = tmp_path / "stranger.xml"
        xml.write_text(tls.node_profile(addresses[2], None, ports, tmp_path / "other" / "stranger"))
        return {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SYSTEM_DEFAULT", "FASTRTPS_DEFAULT_PROFILES_FILE": str(xml)}

    heard = _split_collect(tmp_path, credentials, {"foreign_certificate": foreign_certificate, "plain_udp": plain_udp})
    assert heard == {"foreign_certificate": 0, "plain_udp": 0}
