"""Shared fixtures: a DDS domain of the test's own, nodes started as separate processes, an rclpy client node."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from cassl.launch.launcher import die_with_parent
from cassl.ros_env import claim_domain_id, remove_stale_shared_memory, ros_environment

# The files whose graphs take minutes, first: scripts/test runs the suite on pytest-xdist workers a file at a time,
# and the other files then fill the time around these instead of leaving one worker on them at the end.
LONGEST_FIRST = ("tests/orchestrator/test_run.py", "tests/orchestrator/test_split_graph.py",
                 "tests/orchestrator/test_fetch_graph.py")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    first = {path: rank for rank, path in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: first.get(item.nodeid.split("::")[0], len(first)))  # stable: the rest as collected


@pytest.fixture
def ros_env(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[dict[str, str]]:
    """Environment for this test's graph: its own domain, discovery on localhost, logs under tmp_path.

    The test process's own os.environ is set the same way, so rclpy in the test joins the same graph.
    Fast DDS shared memory left by processes an earlier test killed is removed first.
    """
    remove_stale_shared_memory()
    domain, handle = claim_domain_id()
    env = ros_environment(domain, "LOCALHOST", tmp_path / "ros_logs")
    for key, value in env.items():
        monkeypatch.setenv(key, value)
    yield env
    handle.close()


class NodeProcesses:
    """Starts registered nodes as child processes; stops them all (and checks they are gone) at teardown."""

    def __init__(self, env: dict[str, str], cwd: Path) -> None:
        self.env, self.cwd = env, cwd
        self.processes: list[tuple[str, subprocess.Popen, Path]] = []

    def __call__(self, name: str, params_file: Path | str | None = None, extra_args: tuple[str, ...] = (),
                 parameters: dict | None = None) -> subprocess.Popen:
        args = [sys.executable, "-m", "cassl.run_node", name, "--ros-args"]
        if params_file:
            args += ["--params-file", str(params_file)]
        for key, value in (parameters or {}).items():
            args += ["-p", f"{key}:={value}"]
        args += list(extra_args)
        log = self.cwd / f"{name}-{len(self.processes)}.log"
        # dies with pytest: a node left running would hold the domain that the next claim of its id reuses
        process = subprocess.Popen(args, env=self.env, cwd=self.cwd, stdout=log.open("w"), stderr=subprocess.STDOUT,
                                   start_new_session=True, preexec_fn=die_with_parent)
        self.processes.append((name, process, log))
        return process

    def output(self, process: subprocess.Popen) -> str:
        """What a started process has printed so far."""
        return next(log.read_text() for _, p, log in self.processes if p is process)

    def stop_all(self) -> None:
        for _, process, _ in reversed(self.processes):
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGINT)
        deadline = time.monotonic() + 15
        for _, process, _ in self.processes:
            try:
                process.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()


@pytest.fixture
def start_node(ros_env: dict[str, str], tmp_path: Path) -> Iterator[NodeProcesses]:
    """start_node(name, params_file=None, extra_args=(), parameters=None) -> Popen, in this test's domain."""
    nodes = NodeProcesses(ros_env, tmp_path)
    yield nodes
    nodes.stop_all()


@pytest.fixture
def ros_node(ros_env: dict[str, str]):
    """An rclpy node in the test process, in its own context on the test's domain."""
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context, domain_id=int(ros_env["ROS_DOMAIN_ID"]))
    node = rclpy.create_node("test_client", context=context)
    yield node
    node.destroy_node()
    context.try_shutdown()


def _spin_until(node, condition, timeout: float = 10.0) -> bool:
    """Spin `node` until condition() is true or `timeout` seconds pass; return condition()."""
    from rclpy.executors import SingleThreadedExecutor

    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    deadline = time.monotonic() + timeout
    try:
        while not condition() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
    finally:
        executor.remove_node(node)
        executor.shutdown()  # now, while the context lives (garbage collection after its shutdown raises)
    return condition()


def call_until_answered(node, client, request, timeout: float = 20.0, tries: int = 3):
    """An idempotent service call, sent again when a try gets no answer (the first response after
    wait_for_service can be lost while discovery completes); AssertionError after `tries` tries."""
    for _ in range(tries):
        future = client.call_async(request)
        if _spin_until(node, future.done, timeout / tries):
            return future.result()
        client.remove_pending_request(future)
    raise AssertionError(f"{client.srv_name}: no answer in {tries} tries of {timeout / tries:g} s")


class SpinUntil:
    """spin_until(node, condition, timeout=10.0) -> bool: spin until condition() holds;
    spin_until.call(node, client, request, timeout=20.0): an idempotent call, sent again when unanswered."""

    def __call__(self, node, condition, timeout: float = 10.0) -> bool:
        return _spin_until(node, condition, timeout)

    call = staticmethod(call_until_answered)


@pytest.fixture
def spin_until():
    return SpinUntil()
