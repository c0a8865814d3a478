"""The removal of Fast DDS shared memory left by killed processes: leftovers go, what a living process holds stays."""

import fcntl
import os
import signal
from pathlib import Path

from ipc_peer import start_peer

from cassl.ros_env import SHM_DIR, remove_stale_shared_memory
from cassl_msgs.srv import GetGraspPolicy


def _touch(directory: Path, *names: str) -> None:
    for name in names:
        (directory / name).write_bytes(b"")


def test_only_files_whose_every_lock_is_free_are_removed(tmp_path):
    _touch(tmp_path, "fastrtps_port7411", "fastrtps_port7411_el", "sem.fastrtps_port7411_mutex",  # dead port
           "fastrtps_00a056646fe0a239", "fastrtps_00a056646fe0a239_el",  # dead segment
           "fastdds_port7413", "fastdds_port7413_el",  # dead port, a later Fast DDS's name
           "fastrtps_port7415", "fastrtps_port7415_el", "fastrtps_port7415_sl", "sem.fastrtps_port7415_mutex",
           "fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el",
           "fastrtps_port7417",  # no lock file: not known to be dead
           "other_el", "lttng-ust-wait-6")
    with (tmp_path / "fastrtps_port7415_el").open("ab") as held, (tmp_path / "fastrtps_0123456789abcdef_el").open(
            "ab") as segment:
        fcntl.flock(held, fcntl.LOCK_SH)  # a living owner holds one of the port's two locks
        fcntl.flock(segment, fcntl.LOCK_EX)
        assert remove_stale_shared_memory(tmp_path) == 3
        assert remove_stale_shared_memory(tmp_path) == 0
    assert sorted(os.listdir(tmp_path)) == sorted([
        "fastrtps_port7415", "fastrtps_port7415_el", "fastrtps_port7415_sl", "sem.fastrtps_port7415_mutex",
        "fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el", "fastrtps_port7417", "other_el",
        "lttng-ust-wait-6"])
    assert remove_stale_shared_memory(tmp_path / "missing") == 0


def _shm() -> set[str]:
    return set(os.listdir(SHM_DIR))


def _owned_by(pid: int) -> set[str]:
    """The /dev/shm files of the Fast DDS segments and ports whose lock files only `pid` holds (read from
    /proc/locks, so other processes on the machine, a study's nodes say, do not count)."""
    holders: dict[int, set[int]] = {}
    for fields in (line.split() for line in Path("/proc/locks").read_text().splitlines()):
        if fields[1] == "FLOCK":  # "1: FLOCK ADVISORY WRITE <pid> <major>:<minor>:<inode> 0 EOF"
            holders.setdefault(int(fields[5].rsplit(":", 1)[1]), set()).add(int(fields[4]))
    names, owners = _shm(), {}
    for name in names:
        if name.endswith(("_el", "_sl")):
            try:
                owners.setdefault(name[:-3], set()).update(holders.get((SHM_DIR / name).stat().st_ino, set()))
            except FileNotFoundError:  # removed meanwhile
                continue
    return {file for base, pids in owners.items() if pids == {pid}
            for file in (base, f"{base}_el", f"{base}_sl", f"sem.{base}_mutex") if file in names}


def test_a_killed_nodes_segment_and_port_are_removed_and_a_living_nodes_keep_working(
        ros_env, tmp_path, ros_node, spin_until):
    client = ros_node.create_client(GetGraspPolicy, "/ipc/policy")
    killed = start_peer(ros_env, tmp_path / "killed.log")
    living = start_peer(ros_env, tmp_path / "living.log")
    killed_files, living_files = _owned_by(killed.pid), _owned_by(living.pid)
    try:
        assert any(name.endswith("_el") for name in killed_files), killed_files  # SHM is in use
        os.killpg(killed.pid, signal.SIGKILL)
        killed.wait(10)
        assert killed_files <= _shm()  # SIGKILL leaves them behind

        assert remove_stale_shared_memory() >= 2  # its segment and its port (others may be stale too)
        assert not killed_files & _shm()
        assert living_files <= _shm()
        assert client.wait_for_service(timeout_sec=10)
        assert spin_until.call(ros_node, client, GetGraspPolicy.Request(), 20) is not None
    finally:
        if killed.poll() is None:  # the test failed before the kill: leave no peer in a domain reused later
            os.killpg(killed.pid, signal.SIGKILL)
        living.send_signal(signal.SIGINT)
        try:
            assert living.wait(30) == 0, (tmp_path / "living.log").read_text()
        finally:
            if living.poll() is None:
                os.killpg(living.pid, signal.SIGKILL)
