"""Run a graph: one child process per node, output prefixed with the node's name, ordered shutdown.

Children run in the run folder, so relative output paths in node parameters (e.g. the recorder's
bag_dir) land there.

Nodes start in file order and stop in reverse order (SIGINT, then SIGTERM, then SIGKILL after
timeouts), when the launcher gets SIGINT/SIGTERM or when a required node exits. A node with `respawn`
that crashes (killed by a signal, or an exit code other than 0 and 2) is started again after its
respawn_delay instead, at most RESPAWN_LIMIT times in RESPAWN_WINDOW seconds; then its crash stops the
graph as any other. Each crash of a respawned node is a line of RUN_DIR/respawns.log (time, node, exit
code), written at once: the orchestrator re-runs a trial during which the log grew. Every child asks the
kernel for SIGKILL should the launcher itself die (PR_SET_PDEATHSIG), so no child outlives it. Before the
graph starts, before a node is restarted and after the graph stops, the Fast DDS shared memory left by killed
processes is removed (cassl.ros_env.remove_stale_shared_memory). While it runs, its manifest (cassl.launch.health)
says which nodes `cassl health` should find.
Exit code: 0 after a requested stop or a required node finishing with 0; the node's code (2 for bad
configuration, 4 when it could not write to disk, else 1) when a required node fails; CRASHED (3) when
it was killed by a signal.
"""

from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from cassl.launch.graph import Graph, NodeSpec
from cassl.launch.health import Manifest
from cassl.ros_env import remove_stale_shared_memory
from cassl_base.errors import EXIT_DISK_FULL, ConfigError

PR_SET_PDEATHSIG = 1
RESPAWN_LIMIT, RESPAWN_WINDOW = 5, 600.0
RESPAWNS = "respawns.log"
CRASHED = 3  # exit code: a required node was killed by a signal (the graph can be run again to resume)


def recent_crashes(crashes: list[float]) -> list[float]:
    """The crash times still inside RESPAWN_WINDOW, and one more now (more than RESPAWN_LIMIT: give up)."""
    now = time.monotonic()
    return [t for t in crashes if now - t < RESPAWN_WINDOW] + [now]


_prctl = ctypes.CDLL(None, use_errno=True).prctl  # looked up here: no dynamic loading in a forked child


def die_with_parent() -> None:
    """In a child before it runs (Popen's preexec_fn): the kernel SIGKILLs it when its parent dies."""
    _prctl(PR_SET_PDEATHSIG, signal.SIGKILL)


@dataclass
class Child:
    spec: NodeSpec
    process: subprocess.Popen
    reader: threading.Thread
    reported: bool = False
    restart_at: float | None = None  # monotonic time of a scheduled respawn
    crashes: list[float] = field(default_factory=list)  # monotonic times of its crashes


class Launcher:
    """Starts a graph's nodes as processes and supervises them until a stop."""

    def __init__(self, graph: Graph, env: dict[str, str], run_dir: Path, stop_timeout: float = 10.0) -> None:
        self.graph = graph
        self.env = env
        self.run_dir = run_dir
        self.stop_timeout = stop_timeout
        self.children: list[Child] = []
        self._stop = threading.Event()
        self._print_lock = threading.Lock()

    def run(self) -> int:
        """Start every node, wait for a stop, stop every node; return the exit code."""
        previous = {s: signal.signal(s, lambda *_: self._stop.set()) for s in (signal.SIGINT, signal.SIGTERM)}
        with Manifest.of(self.graph, self.env, self.run_dir):
            try:
                code = 0
                self._remove_stale_shared_memory()
                for spec in self.graph.nodes:
                    if self._stop.is_set():
                        break
                    self.children.append(self._start(spec))
                while not self._stop.is_set():
                    code = self._check_children()
                    if code is not None:
                        break
                    self._stop.wait(0.1)
                else:
                    code = 0
                self.stop()
                self._remove_stale_shared_memory()
                return code
            finally:
                for sig, handler in previous.items():
                    signal.signal(sig, handler)

    def stop(self) -> None:
        """Stop the running children in reverse start order (a scheduled respawn is dropped)."""
        for child in reversed(self.children):
            if child.restart_at is None and child.process.poll() is None:
                self._stop_one(child)
        for child in self.children:
            child.reader.join(timeout=2.0)

    def _start(self, spec: NodeSpec) -> Child:
        process = subprocess.Popen(
            [sys.executable, "-m", "cassl.run_node", spec.node, *spec.ros_args(self.run_dir)],
            env={**self.env, **spec.environment}, cwd=self.run_dir, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            start_new_session=True, preexec_fn=die_with_parent,
        )
        reader = threading.Thread(target=self._relay, args=(spec.name, process), daemon=True)
        reader.start()
        self._say(f"started {spec.name} ({spec.node}), pid {process.pid}")
        return Child(spec, process, reader)

    def _check_children(self) -> int | None:
        """None while the graph should go on, else the launcher's exit code."""
        for i, child in enumerate(self.children):
            if child.restart_at is not None:
                if time.monotonic() >= child.restart_at:
                    self._remove_stale_shared_memory()
                    self.children[i] = self._start(child.spec)
                    self.children[i].crashes = child.crashes
                continue
            code = child.process.poll()
            if code is None or child.reported:
                continue
            child.reported = True
            if self._respawn(child, code):
                continue
            if not child.spec.required:
                self._say(f"{child.spec.name} exited with code {code} (not required; the graph goes on)")
                continue
            if code == 0:
                self._say(f"required node {child.spec.name} finished; stopping the graph")
                return 0
            reason = {2: "bad configuration", 1: "crashed", EXIT_DISK_FULL: "could not write to disk"}.get(
                code, "crashed" if code < 0 else "failed")
            self._say(f"error: required node '{child.spec.name}' exited with code {code} ({reason})", error=True)
            return code if code in (2, EXIT_DISK_FULL) else CRASHED if code < 0 else 1
        return None

    def _respawn(self, child: Child, code: int) -> bool:
        """Schedule a crashed respawn node's restart (and log the crash); False when it may not respawn."""
        if not child.spec.respawn or code in (0, 2):
            return False
        child.crashes = recent_crashes(child.crashes)
        if len(child.crashes) > RESPAWN_LIMIT:
            self._say(f"{child.spec.name} crashed {len(child.crashes)} times in {RESPAWN_WINDOW / 60:g} min: "
                      "not restarted again", error=True)
            return False
        with (self.run_dir / RESPAWNS).open("a") as log:
            log.write(f"{time.time():.3f} {child.spec.name} {code}\n")
        child.restart_at = child.crashes[-1] + child.spec.respawn_delay
        self._say(f"{child.spec.name} exited with code {code} (crashed); restarting it in "
                  f"{child.spec.respawn_delay:g} s "
                  f"(crash {len(child.crashes)} of at most {RESPAWN_LIMIT} in {RESPAWN_WINDOW / 60:g} min)")
        return True

    def _remove_stale_shared_memory(self) -> None:
        removed = remove_stale_shared_memory()
        if removed:
            self._say(f"removed {removed} shared-memory segment(s) and port(s) left in /dev/shm by killed processes")

    def _stop_one(self, child: Child) -> None:
        for sig, timeout in ((signal.SIGINT, self.stop_timeout), (signal.SIGTERM, 3.0), (signal.SIGKILL, 3.0)):
            try:
                os.killpg(child.process.pid, sig)
            except ProcessLookupError:
                return
            try:
                child.process.wait(timeout)
                self._say(f"stopped {child.spec.name} (exit code {child.process.returncode})")
                return
            except subprocess.TimeoutExpired:
                self._say(f"{child.spec.name} did not stop on {signal.Signals(sig).name}")

    def _relay(self, name: str, process: subprocess.Popen) -> None:
        for raw in process.stdout:
            self._print(f"[{name}] {raw.decode(errors='replace').rstrip()}")

    def _say(self, text: str, error: bool = False) -> None:
        self._print(f"[launch] {text}", sys.stderr if error else sys.stdout)

    def _print(self, line: str, stream=None) -> None:
        with self._print_lock:
            print(line, file=stream or sys.stdout, flush=True)


def run_single_process(graph: Graph, env: dict[str, str], run_dir: Path) -> int:
    """Run every node of the graph in this process, in one MultiThreadedExecutor."""
    from cassl.run_node import spin_nodes

    if any(spec.environment for spec in graph.nodes):
        raise ConfigError("--single-process runs every node in one participant: not on a TLS link")
    os.environ.clear()
    os.environ.update(env)
    os.chdir(run_dir)
    with Manifest.of(graph, env, run_dir):
        return spin_nodes([(spec.node, spec.name, spec.ros_args(run_dir)) for spec in graph.nodes])
