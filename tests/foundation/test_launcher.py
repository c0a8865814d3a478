"""`cassl launch`: nodes in separate processes, ordered stop, required-node failure, no orphans, bad input."""

import os
import re
import signal
import subprocess
import sys
import threading
import time
from dataclasses import replace
from pathlib import Path

import pytest
import yaml

from cassl.launch.graph import load_graph
from cassl.launch.health import Manifest
from cassl.launch.launcher import RESPAWN_LIMIT, die_with_parent
from cassl.ros_env import remove_stale_shared_memory

CONFIG = Path(__file__).resolve().parents[2] / "config"


def alive(pid: int) -> bool:
    """True while the process exists and is not a zombie."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state not in {"Z", "X"}


class Launch:
    """`cassl launch` in a child process, its output collected line by line. One a test leaves running (it
    failed before stopping it) is killed after the test, and its nodes with it (PR_SET_PDEATHSIG)."""

    started: list[subprocess.Popen] = []

    def __init__(self, graph: Path, env: dict, run_dir: Path, *extra: str) -> None:
        self.process = subprocess.Popen(
            [sys.executable, "-m", "cassl.cli", "launch", str(graph), "--run-dir", str(run_dir), *extra],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
            preexec_fn=die_with_parent,
        )
        Launch.started.append(self.process)
        self.lines: list[str] = []
        self.errors: list[str] = []
        self.readers = [threading.Thread(target=lambda s=stream, k=sink: k.extend(iter(s.readline, "")), daemon=True)
                        for stream, sink in ((self.process.stdout, self.lines), (self.process.stderr, self.errors))]
        for reader in self.readers:
            reader.start()

    def wait(self, timeout: float) -> int:
        """The launcher's exit code, once every line it printed has been read."""
        code = self.process.wait(timeout)
        for reader in self.readers:
            reader.join(10)
        return code

    def wait_for(self, pattern: str, count: int = 1, timeout: float = 30.0) -> None:
        deadline = time.monotonic() + timeout
        while sum(bool(re.search(pattern, line)) for line in list(self.lines)) < count:
            assert time.monotonic() < deadline, f"no {pattern!r} in output:\n{''.join(self.lines + self.errors)}"
            assert self.process.poll() is None, f"launcher exited early:\n{''.join(self.lines + self.errors)}"
            time.sleep(0.05)

    def pids(self) -> dict[str, int]:
        found = (re.search(r"started (\w+) \(\w+\), pid (\d+)", line) for line in self.lines)
        return {m.group(1): int(m.group(2)) for m in found if m}

    def output(self) -> str:
        return "".join(self.lines + self.errors)


@pytest.fixture(autouse=True)
def no_launcher_left():
    yield
    while Launch.started:
        process = Launch.started.pop()
        if process.poll() is None:
            process.kill()
            process.wait(30)


def write_graph(tmp_path: Path, nodes: list[dict]) -> Path:
    path = tmp_path / "graph.yaml"
    path.write_text(yaml.safe_dump({"nodes": nodes}))
    return path


def demo_graph(tmp_path: Path) -> Path:
    return write_graph(tmp_path, [
        {"name": "recorder", "node": "recorder", "params": str(CONFIG / "demo" / "recorder.yaml")},
        {"name": "head_camera", "node": "pattern_camera", "parameters": {"rate": 10.0}},
        {"name": "policy_echo", "node": "policy_echo"},
    ])


def started_graph(tmp_path: Path, ros_env: dict, *extra: str) -> Launch:
    launch = Launch(demo_graph(tmp_path), ros_env, tmp_path / "run", *extra)
    launch.wait_for(r"\[launch\] started", 3)
    launch.wait_for(r"\[recorder\].*recording 4 topics")
    return launch


def assert_all_gone(pids) -> None:
    deadline = time.monotonic() + 10
    while any(alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not [p for p in pids if alive(p)], "child processes left running"


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_stops_every_node_in_reverse_order_and_exits_0(sig, tmp_path, ros_env):
    launch = started_graph(tmp_path, ros_env)
    pids = launch.pids()
    assert set(pids) == {"recorder", "head_camera", "policy_echo"} and all(alive(p) for p in pids.values())
    launch.process.send_signal(sig)
    assert launch.wait(60) == 0, launch.output()
    stopped = re.compile(r"\[launch\] stopped (\w+) \(exit code 0\)")
    stops = [m.group(1) for m in (stopped.search(line) for line in launch.lines) if m]
    assert stops == ["policy_echo", "head_camera", "recorder"], launch.output()
    assert_all_gone(pids.values())
    (bag,) = (tmp_path / "run" / "bags").iterdir()  # relative bag_dir lands in the run folder
    assert (bag / "metadata.yaml").exists()  # the recorder closed its bag


def test_log_level_reaches_every_node(tmp_path, ros_env):
    launch = started_graph(tmp_path, ros_env, "--log-level", "debug")
    for node in ("recorder", "head_camera", "policy_echo"):
        launch.wait_for(rf"\[{node}\] \[DEBUG\]")
    launch.process.send_signal(signal.SIGINT)
    assert launch.wait(60) == 0, launch.output()


def test_crashed_required_node_stops_the_graph_and_is_named(tmp_path, ros_env):
    launch = started_graph(tmp_path, ros_env)
    pids = launch.pids()
    os.kill(pids["head_camera"], signal.SIGKILL)
    assert launch.wait(60) == 3  # CRASHED: killed by a signal
    assert "required node 'head_camera' exited with code -9" in launch.output()
    assert_all_gone(pids.values())


def test_a_crashed_respawn_node_is_started_again_and_logged_until_its_limit(tmp_path, ros_env):
    graph = write_graph(tmp_path, [
        {"name": "head_camera", "node": "pattern_camera", "parameters": {"rate": 10.0}},
        {"name": "other_camera", "node": "pattern_camera", "respawn": True, "respawn_delay": 0.2,
         "parameters": {"rate": 10.0}, "namespace": "/other"},
    ])
    launch = Launch(graph, ros_env, tmp_path / "run")
    launch.wait_for(r"\[launch\] started", 2)
    first = launch.pids()
    for crash in range(1, RESPAWN_LIMIT + 1):
        os.kill(launch.pids()["other_camera"], signal.SIGKILL)
        launch.wait_for(rf"other_camera exited with code -9 \(crashed\); restarting it in 0.2 s \(crash {crash} of")
        launch.wait_for(r"started other_camera", crash + 1)
    log = (tmp_path / "run" / "respawns.log").read_text().splitlines()
    assert [line.split()[1:] for line in log] == [["other_camera", "-9"]] * RESPAWN_LIMIT
    assert launch.pids()["head_camera"] == first["head_camera"] and launch.process.poll() is None
    last = launch.pids()["other_camera"]
    deadline = time.monotonic() + 30
    while "/dev/shm/fastrtps_" not in Path(f"/proc/{last}/maps").read_text():  # it has joined the graph
        assert time.monotonic() < deadline, "the restarted camera never mapped its Fast DDS segment"
        time.sleep(0.05)
    os.kill(last, signal.SIGKILL)  # one crash too many: the graph stops, and leaves no shared memory behind
    assert launch.wait(60) == 3
    assert f"other_camera crashed {RESPAWN_LIMIT + 1} times in 10 min: not restarted again" in launch.output()
    assert_all_gone([first["head_camera"], launch.pids()["other_camera"]])
    assert "shared-memory segment(s) and port(s) left in /dev/shm by killed processes" in launch.output()
    assert remove_stale_shared_memory() == 0  # the launcher removed what its killed nodes left


def test_a_respawn_node_that_exits_0_or_2_is_not_restarted(tmp_path, ros_env):
    graph = write_graph(tmp_path, [
        {"name": "head_camera", "node": "pattern_camera", "parameters": {"rate": 10.0}},
        {"name": "short_camera", "node": "pattern_camera", "respawn": True, "required": False,
         "parameters": {"rate": 50.0, "count": 5}, "namespace": "/other"},
    ])
    launch = Launch(graph, ros_env, tmp_path / "run")
    launch.wait_for(r"short_camera exited with code 0 \(not required")
    assert "restarting" not in launch.output() and not (tmp_path / "run" / "respawns.log").exists()
    launch.process.send_signal(signal.SIGINT)
    assert launch.wait(30) == 0


def test_killed_launcher_leaves_no_child(tmp_path, ros_env):
    launch = started_graph(tmp_path, ros_env)
    pids = launch.pids()
    launch.process.kill()
    launch.wait(10)
    assert_all_gone(pids.values())


def test_optional_node_exit_does_not_stop_the_graph(tmp_path, ros_env):
    graph = write_graph(tmp_path, [
        {"name": "head_camera", "node": "pattern_camera", "parameters": {"rate": 10.0}},
        {"name": "short_camera", "node": "pattern_camera", "required": False,
         "parameters": {"rate": 50.0, "count": 5}, "namespace": "/other"},
    ])
    launch = Launch(graph, ros_env, tmp_path / "run")
    launch.wait_for(r"short_camera exited with code 0 \(not required")
    assert launch.process.poll() is None
    launch.process.send_signal(signal.SIGINT)
    assert launch.wait(30) == 0


def test_single_process_mode_runs_and_stops_cleanly(tmp_path, ros_env, ros_node, spin_until):
    from sensor_msgs.msg import Image

    frames: list[Image] = []
    ros_node.create_subscription(Image, "/head_camera/rgb/image_raw", frames.append, 10)
    launch = Launch(demo_graph(tmp_path), ros_env, tmp_path / "run", "--single-process")
    assert spin_until(ros_node, lambda: len(frames) >= 3, 30), launch.output()
    launch.process.send_signal(signal.SIGINT)
    assert launch.wait(30) == 0, launch.output()
    (bag,) = (tmp_path / "run" / "bags").iterdir()
    assert (bag / "metadata.yaml").exists()


class HeldStart:
    """The recorder as a node process (tests/foundation/held_start.py) whose constructor waits, after it logged
    "recording ...", until release(): signals sent in between reach it exactly while it is starting."""

    def __init__(self, tmp_path: Path, env: dict) -> None:
        self.go = tmp_path / "go"
        self.bags = tmp_path / "bags"
        self.process = subprocess.Popen(
            [sys.executable, str(Path(__file__).with_name("held_start.py")), str(self.go), "--ros-args",
             "--params-file", str(CONFIG / "demo" / "recorder.yaml"), "-p", f"bag_dir:={self.bags}"],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True,
            preexec_fn=die_with_parent,
        )
        self.lines: list[str] = []
        self.reader = threading.Thread(target=lambda: self.lines.extend(iter(self.process.stdout.readline, "")),
                                       daemon=True)
        self.reader.start()
        deadline = time.monotonic() + 30
        while "held\n" not in self.lines:
            assert time.monotonic() < deadline and self.process.poll() is None, "".join(self.lines)
            time.sleep(0.02)
        assert any("recording 4 topics" in line for line in self.lines)

    def release(self) -> int:
        self.go.touch()
        return self.wait(30)

    def wait(self, timeout: float) -> int:
        code = self.process.wait(timeout)
        self.reader.join(10)  # every line read
        return code


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_while_a_node_starts_stops_it_once_started_and_closes_its_bag(sig, tmp_path, ros_env):
    held = HeldStart(tmp_path, ros_env)
    held.process.send_signal(sig)
    time.sleep(0.2)  # the signal is handled while the constructor still waits
    assert held.release() == 0, "".join(held.lines)
    (bag,) = held.bags.iterdir()
    assert (bag / "metadata.yaml").exists(), "".join(held.lines)
    assert any("closed" in line for line in held.lines)


def test_second_signal_while_a_node_starts_exits_1_naming_it(tmp_path, ros_env):
    held = HeldStart(tmp_path, ros_env)
    held.process.send_signal(signal.SIGINT)
    held.process.send_signal(signal.SIGTERM)  # as the launcher does when SIGINT did not stop a node in time
    assert held.wait(30) == 1, "".join(held.lines)
    assert "error: recorder: interrupted while starting, what it had opened is not closed\n" in held.lines


@pytest.mark.parametrize("graph_text, message", [
    ("nodes: [ {name: a, node: recorder", "malformed YAML"),
    ("nodes: 3", "expected a mapping with a non-empty 'nodes' list"),
    ("nodes: [{name: cam, node: no_such_node}]", "unknown node 'no_such_node'"),
    ("nodes: [{name: cam, node: pattern_camera, colour: red}]", "unknown key(s) colour"),
    ("nodes: [{node: pattern_camera, params: missing.yaml}]", "missing.yaml not found"),
    ("nodes: [{node: pattern_camera}, {node: pattern_camera}]", "duplicate node name(s) pattern_camera"),
])
def test_bad_graph_gives_one_line_error_and_exit_2(graph_text, message, tmp_path, ros_env):
    graph = tmp_path / "graph.yaml"
    graph.write_text(graph_text)
    result = subprocess.run([sys.executable, "-m", "cassl.cli", "launch", str(graph)], env=ros_env,
                            capture_output=True, text=True, timeout=30)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and message in result.stderr and "Traceback" not in result.stderr


def test_unknown_topic_type_is_a_clear_error_with_exit_2(tmp_path, ros_env):
    graph = write_graph(tmp_path, [{"name": "recorder", "node": "recorder", "parameters": {
        "topics": ["/a"], "types": ["foo_msgs/msg/Nope"], "bag_dir": str(tmp_path / "bags")}}])
    launch = Launch(graph, ros_env, tmp_path / "run")
    assert launch.wait(30) == 2
    assert "error: recorder: unknown message type 'foo_msgs/msg/Nope'" in launch.output()
    assert "required node 'recorder' exited with code 2 (bad configuration)" in launch.output()
    assert "Traceback" not in launch.output()


def test_health_finds_every_node_of_a_running_graph_and_names_one_missing(tmp_path, ros_env):
    """`cassl health RUN_DIR` exits 0 once the graph's nodes are discovered; a manifest naming a node that no
    process runs is unhealthy, that node named; a stopped graph leaves no manifest."""
    launch = started_graph(tmp_path, ros_env)
    health = lambda run_dir, *extra: subprocess.run(  # noqa: E731
        [sys.executable, "-m", "cassl.cli", "health", str(run_dir), *extra], env=ros_env, capture_output=True,
        text=True, timeout=60)
    ok = health(tmp_path / "run")
    assert ok.returncode == 0 and "all 3 nodes discovered" in ok.stdout, ok.stdout + ok.stderr

    manifest = Manifest.of(load_graph(demo_graph(tmp_path)), ros_env, tmp_path / "other")
    manifest = replace(manifest, pid=os.getpid(), nodes=(*manifest.nodes, "/robot_0/absent"))
    (tmp_path / "other").mkdir()
    with manifest:
        bad = health(tmp_path / "other", "--timeout", "3")
    assert bad.returncode == 1 and "not discovered in 3 s: " in bad.stderr, bad.stdout + bad.stderr
    assert bad.stderr.strip().endswith("/robot_0/absent")  # (the others may not all have answered in 3 s)

    launch.process.send_signal(signal.SIGINT)
    assert launch.wait(60) == 0, launch.output()
    gone = health(tmp_path / "run")
    assert gone.returncode == 1 and "no graph is running from" in gone.stderr


def test_the_demo_records_every_answer_of_its_policy_stand_in(tmp_path, ros_env):
    """`cassl demo` calls the policy stand-in as soon as it is up: every answer is in the bag, however late
    discovery pairs the stand-in with the recorder."""
    demo = subprocess.run([sys.executable, "-m", "cassl.cli", "demo", "--seconds", "1", "--run-dir",
                           str(tmp_path / "demo")], env=ros_env,  # a free domain of its own, as a user runs it
                          capture_output=True, text=True, timeout=120)
    assert demo.returncode == 0 and "trial records: 10 of 10 expected" in demo.stdout, demo.stdout[-2000:]
