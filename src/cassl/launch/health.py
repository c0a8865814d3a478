"""A running graph's readiness, as a container's HEALTHCHECK or a script asks it.

While a launcher runs it keeps a manifest in MANIFEST_DIR (one file per launcher, removed when it stops): its
run folder, the DDS environment its nodes share and their fully qualified names. A graph is ready when every
one of those names is discovered over DDS, from a participant in the same environment: what `ros2 node list`
would show, so a node that has started but not yet created its interfaces' participant does not count.
"""

from __future__ import annotations

import json
import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from cassl.launch.graph import Graph
from cassl_base.errors import ConfigError

MANIFEST_DIR = Path(tempfile.gettempdir()) / "cassl-graphs"
SHARED_PREFIXES = ("ROS_", "RMW_", "FASTRTPS_", "FASTDDS_")  # the environment a participant needs to join the graph


@dataclass(frozen=True)
class Manifest:
    """What a launcher runs: its pid, run folder, the nodes' DDS environment and names; `tls` when each node
    has its own credentials (a participant of another cannot join)."""
    pid: int
    run_dir: str
    environment: dict[str, str]
    nodes: tuple[str, ...]
    tls: bool

    @classmethod
    def of(cls, graph: Graph, env: dict[str, str], run_dir: Path) -> "Manifest":
        names = tuple(qualified_name(spec.namespace, spec.name) for spec in graph.nodes)
        shared = {k: v for k, v in env.items() if k.startswith(SHARED_PREFIXES)}
        tls = any(spec.environment for spec in graph.nodes)
        return cls(os.getpid(), str(run_dir), shared, names, tls)

    @property
    def path(self) -> Path:
        return MANIFEST_DIR / f"launch-{self.pid}.json"

    def __enter__(self) -> "Manifest":
        """Written while the launcher runs: `with Manifest.of(...):`."""
        MANIFEST_DIR.mkdir(parents=True, exist_ok=True)
        partial = self.path.with_suffix(".part")
        partial.write_text(json.dumps({**self.__dict__, "nodes": list(self.nodes)}))
        partial.replace(self.path)
        return self

    def __exit__(self, *exc) -> None:
        self.path.unlink(missing_ok=True)

    @classmethod
    def read(cls, path: Path) -> "Manifest":
        try:
            data = json.loads(path.read_text())
            return cls(int(data["pid"]), str(data["run_dir"]), dict(data["environment"]), tuple(data["nodes"]),
                       bool(data["tls"]))
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise ConfigError(f"{path} is not a launcher's manifest ({exc})") from None


def running_manifests(directory: Path = MANIFEST_DIR) -> list[Manifest]:
    """The manifests of the launchers still running on this machine (those of killed ones are removed)."""
    found = []
    for path in sorted(directory.glob("launch-*.json")):
        try:
            manifest = Manifest.read(path)
        except ConfigError:
            continue  # being replaced, or not ours
        if _alive(manifest.pid):
            found.append(manifest)
        else:
            path.unlink(missing_ok=True)
    return found


def missing_nodes(expected: tuple[str, ...], discovered: list[tuple[str, str]]) -> list[str]:
    """The expected fully qualified names not among the discovered (name, namespace) pairs."""
    names = {qualified_name(ns, name) for name, ns in discovered}
    return [n for n in expected if n not in names]


def qualified_name(namespace: str, name: str) -> str:
    """'/ns/name' ('/name' in the root namespace, given as '' or '/')."""
    return f"{namespace.rstrip('/')}/{name}"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def probe(nodes: tuple[str, ...], timeout: float) -> list[str]:
    """The nodes not discovered within `timeout` s, from a participant in this process's environment."""
    import rclpy

    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("cassl_health", context=context, enable_rosout=False,
                                 start_parameter_services=False)
        deadline = time.monotonic() + timeout
        while True:
            missing = missing_nodes(nodes, node.get_node_names_and_namespaces())
            if not missing or time.monotonic() >= deadline:
                return missing
            time.sleep(0.2)
    finally:
        context.try_shutdown()


if __name__ == "__main__":  # python -m cassl.launch.health MANIFEST TIMEOUT, in the manifest's environment
    import sys

    manifest = Manifest.read(Path(sys.argv[1]))
    missing = probe(manifest.nodes, float(sys.argv[2]))
    print(" ".join(missing))
    sys.exit(1 if missing else 0)
