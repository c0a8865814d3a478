"""The removal of Fast DDS shared memory left by killed processes: leftovers go, what a living process holds stays."""

import fcntl
import os
import signal
import subprocess
import sys
from pathlib import Path

from cassl_msgs.srv import GetGraspPolicy

from cassl.ros_env import SHM_DIR, remove_stale_shared_memory

PEER = Path(__file__).with_name("ipc_peer.py")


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


def _start_peer(ros_env, tmp_path, ros_node, spin_until, name: str) -> tuple[subprocess.Popen, set[str]]:
    """Start an IPC peer and return it with the /dev/shm files that appeared while it joined the graph."""
    before = _shm()
    count = ros_node.get_node_names().count("ipc_peer")
    log = (tmp_path / f"{name}.log").open("w")
    process = subprocess.Popen([sys.executable, str(PEER)], env=ros_env, stdout=log, stderr=subprocess.STDOUT,
                               start_new_session=True)
    assert spin_until(ros_node, lambda: ros_node.get_node_names().count("ipc_peer") > count, 30)
    return process, _shm() - before


def test_a_killed_nodes_segment_and_port_are_removed_and_a_living_nodes_keep_working(
        ros_env, tmp_path, ros_node, spin_until):
    client = ros_node.create_client(GetGraspPolicy, "/ipc/policy")
    killed, killed_files = _start_peer(ros_env, tmp_path, ros_node, spin_until, "killed")
    living, living_files = _start_peer(ros_env, tmp_path, ros_node, spin_until, "living")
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
        living.send_signal(signal.SIGINT)
        assert living.wait(10) == 0
