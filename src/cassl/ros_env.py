"""The DDS environment every CASSL process runs in: domain, discovery range, logs, transport profile, and the
removal of the shared memory that killed processes leave behind."""

from __future__ import annotations

import fcntl
import os
import re
from importlib import resources
from pathlib import Path
from typing import TextIO

LOCALHOST = "LOCALHOST"
_PROFILE = resources.files("cassl") / "data" / "fastdds_localhost.xml"
LOCK_DIR = Path("/tmp/cassl-domains")
SHM_DIR = Path("/dev/shm")
# Fast DDS's shared-memory files: a segment or a port, each with a lock file its living owner holds locked
# (Jazzy's Fast DDS 2.14 names them fastrtps_*, later releases fastdds_*).
_SHM_LOCK = re.compile(r"^(fastrtps|fastdds)_(port\d{1,5}|[0-9a-f]{16})_(el|sl)$")


def ros_environment(
    domain_id: int | None = None,
    discovery_range: str | None = None,
    log_dir: Path | None = None,
    base: dict[str, str] | None = None,
) -> dict[str, str]:
    """Return a copy of `base` (default: os.environ) set up for a CASSL graph.

    Discovery stays on this machine (LOCALHOST) unless `discovery_range` or the caller's
    ROS_AUTOMATIC_DISCOVERY_RANGE says otherwise; on LOCALHOST the shared-memory + loopback Fast DDS
    profile is used, so camera images go through shared memory and no packet leaves the machine.
    """
    env = dict(os.environ if base is None else base)
    if domain_id is not None:
        if not 0 <= domain_id <= 232:
            raise ValueError(f"ROS_DOMAIN_ID must be in 0..232, got {domain_id}")
        env["ROS_DOMAIN_ID"] = str(domain_id)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = discovery_range or env.get("ROS_AUTOMATIC_DISCOVERY_RANGE", LOCALHOST)
    env.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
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
