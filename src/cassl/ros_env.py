"""The DDS environment every CASSL process runs in: domain, discovery range, logs, transport profile, and the
removal of the shared memory that killed processes leave behind."""

from __future__ import annotations

import fcntl
import ipaddress
import os
import re
import socket
import tempfile
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TextIO

from cassl_base.errors import ConfigError

LOCALHOST = "LOCALHOST"
SUBNET = "SUBNET"
_PROFILE = resources.files("cassl") / "data" / "fastdds_localhost.xml"
LOCK_DIR = Path("/tmp/cassl-domains")
SHM_DIR = Path("/dev/shm")
# Fast DDS's shared-memory files: a segment or a port, each with a lock file its living owner holds locked
# (Jazzy's Fast DDS 2.14 names them fastrtps_*, later releases fastdds_*).
_SHM_LOCK = re.compile(r"^(fastrtps|fastdds)_(port\d{1,5}|[0-9a-f]{16})_(el|sl)$")


@dataclass(frozen=True)
class HostLink:
    """This host's address on the link to the other hosts of a split graph, theirs, and the credentials folder
    of a TLS link (None: UDP)."""
    address: str
    peers: tuple[str, ...]
    tls: Path | None = None

    @classmethod
    def checked(cls, address: str, peers: list[str], tls: Path | None = None) -> "HostLink":
        """The link, or ConfigError: IPv4 addresses, this host's own, peers other than it and each other."""
        for text in (address, *peers):
            try:
                ipaddress.IPv4Address(text)
            except ValueError:
                raise ConfigError(f"{text!r} is not an IPv4 address (the hosts of a split graph are given by "
                                  "address)") from None
        if address in peers or len(set(peers)) != len(peers):
            raise ConfigError(f"--peers {','.join(peers)}: each other host once, and not this one ({address})")
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
            try:
                probe.bind((address, 0))
            except OSError:
                raise ConfigError(f"--address {address} is not an address of this host") from None
        return cls(address, tuple(peers), tls)

    def profile(self) -> Path:
        """The Fast DDS profile of this host's nodes: shared memory, and UDP through the link's interface only."""
        text = _PROFILE.read_text().replace("<address>127.0.0.1</address>", f"<address>{self.address}</address>")
        text = text.replace("<!-- peers -->", "<maxInitialPeersRange>32</maxInitialPeersRange>")
        path = Path(tempfile.gettempdir()) / "cassl-dds" / f"fastdds_{self.address}.xml"
        path.parent.mkdir(exist_ok=True)
        if not path.is_file() or path.read_text() != text:
            partial = path.with_suffix(f".{os.getpid()}.part")
            partial.write_text(text)
            partial.replace(path)
        return path


def ros_environment(
    domain_id: int | None = None,
    discovery_range: str | None = None,
    log_dir: Path | None = None,
    base: dict[str, str] | None = None,
    link: HostLink | None = None,
) -> dict[str, str]:
    """Return a copy of `base` (default: os.environ) set up for a CASSL graph.

    Discovery stays on this machine (LOCALHOST) unless `discovery_range`, `link` or the caller's
    ROS_AUTOMATIC_DISCOVERY_RANGE says otherwise; on LOCALHOST the shared-memory + loopback Fast DDS
    profile is used, so camera images go through shared memory and no packet leaves the machine.
    With a `link` (a graph split across hosts) discovery is SUBNET with this host and its peers as
    ROS_STATIC_PEERS, and the same profile with the link's address in place of the loopback: nothing is
    sent through another interface. On a TLS link rmw's discovery is left alone (SYSTEM_DEFAULT): each node's
    own profile (cassl.launch.tls) says everything.
    """
    env = dict(os.environ if base is None else base)
    if domain_id is not None:
        if not 0 <= domain_id <= 232:
            raise ValueError(f"ROS_DOMAIN_ID must be in 0..232, got {domain_id}")
        env["ROS_DOMAIN_ID"] = str(domain_id)
    env.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    if link is not None:
        if discovery_range not in (None, SUBNET):
            raise ConfigError("a split graph (--address, --peers) discovers its peers on SUBNET, "
                              f"not {discovery_range}")
        if link.tls is not None:
            env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "SYSTEM_DEFAULT"
            env.pop("ROS_STATIC_PEERS", None)
            env.pop("FASTRTPS_DEFAULT_PROFILES_FILE", None)
        else:
            env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = SUBNET
            env["ROS_STATIC_PEERS"] = ";".join((link.address, *link.peers))
            env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(link.profile())
    else:
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = discovery_range or env.get("ROS_AUTOMATIC_DISCOVERY_RANGE", LOCALHOST)
        env.pop("ROS_STATIC_PEERS", None)
        if env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == LOCALHOST:
            env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(_PROFILE)
        else:
            env.pop("FASTRTPS_DEFAULT_PROFILES_FILE", None)
    if log_dir is not None:
        log_dir.mkdir(parents=True, exist_ok=True)
        env["ROS_LOG_DIR"] = str(log_dir)
    env.setdefault("ROS_LOG_DIR", str(Path.cwd() / "runs" / "logs"))
    env["PYTHONUNBUFFERED"] = "1"
    return env


def claim_domain_id(first: int = 101, last: int = 232) -> tuple[int, TextIO]:
    """A ROS_DOMAIN_ID that no other cooperating process on this machine holds, and the lock holding it.

    Each domain has a lock file under /tmp/cassl-domains; keep the returned handle open while the graph
    runs (closing it releases the domain). Tests, benchmarks and demos use this to never share a graph.
    """
    LOCK_DIR.mkdir(exist_ok=True)
    for domain in range(first, last + 1):
        handle = open(LOCK_DIR / f"{domain}.lock", "w")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return domain, handle
        except BlockingIOError:
            handle.close()
    raise RuntimeError(f"every ROS_DOMAIN_ID in {first}..{last} is in use on this machine")


def remove_stale_shared_memory(directory: Path = SHM_DIR) -> int:
    """Remove the Fast DDS shared-memory segments and ports whose owner process is gone; return how many.

    A node killed by a signal it cannot handle (SIGKILL, a crash) leaves its 16 MB segment and its port behind
    in /dev/shm: a long run with respawns would fill memory, and a later participant that reuses the port
    number can fail to open it ("Failed init_port ... open_and_lock_file failed") and lose its samples.
    An owner that is alive holds its lock file locked; an unlocked one is a leftover (the rule of
    `fastdds shm clean`). The launcher runs this before it starts a graph and before it restarts a node.
    """
    try:
        names = os.listdir(directory)
    except FileNotFoundError:
        return 0
    locks: dict[str, list[str]] = {}
    for name in names:
        if _SHM_LOCK.match(name):
            locks.setdefault(name[:-3], []).append(name)
    removed = 0
    for owned, lock_files in locks.items():
        if any(_is_locked(directory / name) for name in lock_files):
            continue
        for leftover in (owned, *lock_files, f"sem.{owned}_mutex"):
            (directory / leftover).unlink(missing_ok=True)
        removed += 1
    return removed


def _is_locked(lock_file: Path) -> bool:
    try:
        with lock_file.open("ab") as handle:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return False
    except OSError:  # held by its owner
        return True
