"""The graph file: which nodes to start, with which parameters, namespace and remaps.

    domain_id: 42                  # optional; default: $ROS_DOMAIN_ID, else 0
    nodes:
      - name: camera               # ROS node name (unique)
        node: pattern_camera  # registered node (pyproject.toml, cassl.nodes)
        params: ../demo/camera.yaml   # a file or a list of files, relative to this graph file
        parameters: {rate: 30.0}   # inline parameters, applied after the files
        namespace: /robot          # optional
        remap: {image: /head_camera/rgb/image_raw}
        required: true             # default true: when it exits, the whole graph stops
        respawn: true              # default false: a crash (killed, or an exit code other than 0 and 2)
                                   # restarts the node instead, at most RESPAWN_LIMIT times in RESPAWN_WINDOW s
        respawn_delay: 2.0         # s before the restart (default 2)
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from pathlib import Path

import yaml

from cassl.node_registry import node_target
from cassl_base.errors import ConfigError

NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
NODE_KEYS = {"name", "node", "params", "parameters", "namespace", "remap", "required", "respawn", "respawn_delay"}


@dataclass(frozen=True)
class NodeSpec:
    name: str
    node: str
    params: tuple[Path, ...] = ()
    parameters: dict = field(default_factory=dict)
    namespace: str = ""
    remap: dict[str, str] = field(default_factory=dict)
    required: bool = True
    respawn: bool = False
    respawn_delay: float = 2.0
    environment: dict[str, str] = field(default_factory=dict)  # set by the launcher's caller, not the graph file
    log_level: str = ""  # rcl's --log-level (LOG_LEVELS), '' for its default (info): set by `--log-level`

    def parameter_values(self) -> dict:
        """The parameters this node starts with: its files' (for every node, `/**`, or for its name), then the
        inline ones."""
        values: dict = {}
        for path in self.params:
            document = yaml.safe_load(path.read_text()) or {}
            for key in ("/**", self.name, f"/{self.name}"):
                values.update((document.get(key) or {}).get("ros__parameters", {}))
        return {**values, **self.parameters}

    def ros_args(self, run_dir: Path) -> list[str]:
        """The `--ros-args ...` list that gives this node its name, namespace, parameters and remaps.

        Inline parameters are written to run_dir/params/NAME.yaml, passed after the graph's files.
        """
        files = list(self.params)
        if self.parameters:
            inline = run_dir / "params" / f"{self.name}.yaml"
            inline.parent.mkdir(parents=True, exist_ok=True)
            inline.write_text(yaml.safe_dump({"/**": {"ros__parameters": self.parameters}}))
            files.append(inline)
        args = ["--ros-args", "-r", f"__node:={self.name}"]
        if self.namespace:
            args += ["-r", f"__ns:={self.namespace}"]
        for path in files:
            args += ["--params-file", str(path)]
        for source, target in self.remap.items():
            args += ["-r", f"{source}:={target}"]
        if self.log_level:
            args += ["--log-level", self.log_level]
        return args


@dataclass(frozen=True)
class Graph:
    path: Path
    nodes: tuple[NodeSpec, ...]
    domain_id: int | None = None


LOG_LEVELS = ("debug", "info", "warn", "error", "fatal")


def with_log_level(graph: Graph, level: str | None) -> Graph:
    """The graph with every node logging at `level` (None: as it is)."""
    if level is None:
        return graph
    return replace(graph, nodes=tuple(replace(n, log_level=level) for n in graph.nodes))


def load_graph(path: Path) -> Graph:
    """Read and check a graph file; any problem raises ConfigError with a one-line reason."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise ConfigError(f"cannot read graph file {path}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark else ""
        raise ConfigError(f"{path}: malformed YAML{where}") from None
    if not isinstance(data, dict) or not isinstance(data.get("nodes"), list) or not data["nodes"]:
        raise ConfigError(f"{path}: expected a mapping with a non-empty 'nodes' list")
    unknown = set(data) - {"nodes", "domain_id"}
    if unknown:
        raise ConfigError(f"{path}: unknown key(s) {', '.join(sorted(unknown))}")
    domain_id = data.get("domain_id")
    if domain_id is not None and (not isinstance(domain_id, int) or not 0 <= domain_id <= 232):
        raise ConfigError(f"{path}: domain_id must be an integer in 0..232")
    nodes = tuple(_node_spec(path, i, entry) for i, entry in enumerate(data["nodes"]))
    names = [n.name for n in nodes]
    duplicated = sorted({n for n in names if names.count(n) > 1})
    if duplicated:
        raise ConfigError(f"{path}: duplicate node name(s) {', '.join(duplicated)}")
    return Graph(path, nodes, domain_id)


def _node_spec(path: Path, index: int, entry) -> NodeSpec:
    where = f"{path}: nodes[{index}]"
    if not isinstance(entry, dict):
        raise ConfigError(f"{where}: expected a mapping")
    unknown = set(entry) - NODE_KEYS
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}")
    node = entry.get("node")
    name = entry.get("name", node)
    if not isinstance(node, str) or not isinstance(name, str) or not NAME.match(name):
        raise ConfigError(f"{where}: needs 'node' (a registered node) and a valid 'name'")
    node_target(node)
    params = entry.get("params", [])
    params = [params] if isinstance(params, str) else params
    if not isinstance(params, list) or not all(isinstance(p, str) for p in params):
        raise ConfigError(f"{where} ({name}): 'params' must be a file or a list of files")
    files = tuple((path.parent / p).resolve() for p in params)
    for file in files:
        if not file.is_file():
            raise ConfigError(f"{where} ({name}): parameter file {file} not found")
    parameters = entry.get("parameters", {})
    remap = entry.get("remap", {})
    namespace = entry.get("namespace", "")
    required = entry.get("required", True)
    if not isinstance(parameters, dict) or not isinstance(remap, dict) or not isinstance(namespace, str) \
            or not isinstance(required, bool):
        raise ConfigError(f"{where} ({name}): 'parameters' and 'remap' must be mappings, 'namespace' a string,"
                          " 'required' true or false")
    respawn, delay = entry.get("respawn", False), entry.get("respawn_delay", 2.0)
    if not isinstance(respawn, bool) or isinstance(delay, bool) or not isinstance(delay, (int, float)) or delay < 0:
        raise ConfigError(f"{where} ({name}): 'respawn' must be true or false, 'respawn_delay' seconds >= 0")
    return NodeSpec(name, node, files, parameters, namespace, {str(k): str(v) for k, v in remap.items()}, required,
                    respawn, float(delay))
