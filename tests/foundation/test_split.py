"""A graph split across hosts: choosing this host's nodes, the link's addresses, and its DDS environment."""

import argparse
import subprocess
import sys
from pathlib import Path

import pytest

from cassl.launch.graph import load_graph
from cassl.launch.robots import with_robots
from cassl.launch.split import host_link, host_part
from cassl.ros_env import HostLink, ros_environment
from cassl_base.errors import ConfigError

GRAPH = Path(__file__).resolve().parents[2] / "config" / "graphs" / "cassl.yaml"


def names(graph) -> list[str]:
    return [n.name for n in graph.nodes]


def test_nodes_are_chosen_by_graph_name_or_registered_node_and_keep_the_graphs_order():
    graph = with_robots(load_graph(GRAPH), 2)
    assert names(host_part(graph, ["sim_world"], None)) == ["sim_world_0", "sim_world_1"]
    assert names(host_part(graph, ["sim_world_1"], None)) == ["sim_world_1"]
    assert names(host_part(graph, None, ["sim_world"])) == ["recorder", "robot_state_0", "robot_state_1",
                                                            "perception_0", "perception_1", "planner_0",
                                                            "planner_1", "policy_server", "orchestrator"]
    assert host_part(graph, None, None) is graph


@pytest.mark.parametrize("nodes, skip, message", [
    (["sim"], None, r"no node sim in the graph \(its nodes: recorder, sim_world,"),
    (["sim_world"], ["recorder"], "give one of them"),
    (None, ["recorder", "sim_world", "robot_state", "perception", "planner", "policy_server", "orchestrator"],
     "leaves no node"),
])
def test_a_choice_that_names_no_node_or_leaves_none_is_refused_in_one_line(nodes, skip, message):
    with pytest.raises(ConfigError, match=message):
        host_part(load_graph(GRAPH), nodes, skip)


def test_a_link_is_this_hosts_address_and_other_peers():
    link = HostLink.checked("127.0.0.1", ["10.1.2.3", "10.1.2.4"])
    assert link == HostLink("127.0.0.1", ("10.1.2.3", "10.1.2.4"))
    for address, peers, message in [
        ("127.0.0.1", ["robot.local"], "'robot.local' is not an IPv4 address"),
        ("127.0.0.1", ["10.1.2.3", "10.1.2.3"], "each other host once"),
        ("127.0.0.1", ["127.0.0.1"], "each other host once"),
        ("192.0.2.77", ["10.1.2.3"], "--address 192.0.2.77 is not an address of this host"),
    ]:
        with pytest.raises(ConfigError, match=message):
            HostLink.checked(address, peers)
    with pytest.raises(ConfigError, match="go together"):
        host_link(argparse.Namespace(address="127.0.0.1", peers=None, tls=None))
    assert host_link(argparse.Namespace(address=None, peers=None, tls=None)) is None


def test_a_links_environment_discovers_the_peers_through_the_links_interface_alone(tmp_path):
    link = HostLink.checked("127.0.0.1", ["10.1.2.3"])
    env = ros_environment(7, None, tmp_path, base={"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}, link=link)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
    assert env["ROS_STATIC_PEERS"] == "127.0.0.1;10.1.2.3"
    profile = Path(env["FASTRTPS_DEFAULT_PROFILES_FILE"]).read_text()
    assert "<type>SHM</type>" in profile and "<maxInitialPeersRange>32</maxInitialPeersRange>" in profile
    assert profile.count("<address>") == 1 and "<useBuiltinTransports>false</useBuiltinTransports>" in profile
    one_host = ros_environment(7, None, tmp_path, base=env)
    assert one_host["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET" and "ROS_STATIC_PEERS" not in one_host
    with pytest.raises(ConfigError, match="SUBNET, not LOCALHOST"):
        ros_environment(7, "LOCALHOST", tmp_path, link=link)


def test_a_split_run_without_a_domain_id_is_refused_before_anything_starts(tmp_path):
    done = subprocess.run([sys.executable, "-m", "cassl.cli", "collect", "--profile", "tiny", "--skip-nodes",
                           "sim_world", "--address", "127.0.0.1", "--peers", "10.1.2.3", "--run-dir",
                           str(tmp_path / "run")], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines()[-1].endswith("needs --domain-id, the same on every host")
    assert not (tmp_path / "run" / "bags").exists()


def test_credentials_that_fast_dds_would_ignore_are_refused_in_one_line(tmp_path):
    from cassl.launch import tls
    tls.make_credentials(tmp_path / "ours", ["robot", "learner"], days=1)
    tls.make_credentials(tmp_path / "theirs", ["stranger"], days=1)
    assert tls.check_credentials(tmp_path / "ours" / "robot") == (tmp_path / "ours" / "robot").resolve()
    mixed = tmp_path / "mixed"
    mixed.mkdir()
    for name, source in (("ca.pem", "ours/robot"), ("cert.pem", "theirs/stranger"), ("key.pem", "theirs/stranger")):
        (mixed / name).write_bytes((tmp_path / source / name).read_bytes())
    with pytest.raises(ConfigError, match="openssl verify"):  # a certificate of another CA
        tls.check_credentials(mixed)
    (mixed / "key.pem").write_bytes((tmp_path / "ours" / "robot" / "key.pem").read_bytes())
    with pytest.raises(ConfigError, match="does not load"):  # a key that is not the certificate's
        tls.check_credentials(mixed)
    (mixed / "key.pem").unlink()
    with pytest.raises(ConfigError, match="no key.pem"):
        tls.check_credentials(mixed)


def test_on_a_tls_link_the_learner_connects_to_each_robot_node_port_and_a_robot_listens_on_its_own(tmp_path):
    from cassl.launch import tls
    folder = tls.make_credentials(tmp_path, ["robot"], days=1)[0]
    graph = with_robots(load_graph(GRAPH), 2)
    learner = tls.with_profiles(graph, host_part(graph, None, ["sim_world"]), "10.0.0.3", ("10.0.0.2",), folder, 5,
                                tmp_path / "dds")
    robot = tls.with_profiles(graph, host_part(graph, ["sim_world"], None), "10.0.0.2", ("10.0.0.3",), folder, 5,
                              tmp_path / "dds")
    orchestrator = Path(learner.nodes[-1].environment["FASTRTPS_DEFAULT_PROFILES_FILE"]).read_text()
    assert "<listening_ports>" not in orchestrator
    ports = [tls.node_port(5, 1), tls.node_port(5, 2)]  # sim_world_0, sim_world_1: graph order, robots expanded
    assert ports == [20161, 20162]
    for port in ports:
        assert f"<address>10.0.0.2</address><physical_port>{port}</physical_port>" in orchestrator
    sim = Path(robot.nodes[1].environment["FASTRTPS_DEFAULT_PROFILES_FILE"]).read_text()
    assert f"<listening_ports><port>{ports[1]}</port></listening_ports>" in sim and "<tcpv4>" not in sim
    assert f"<private_key_file>{folder / 'key.pem'}</private_key_file>" in sim
    with pytest.raises(ConfigError, match="at most 32 nodes"):
        tls.node_port(5, 32)


@pytest.mark.parametrize("command, message", [
    (["launch", str(GRAPH), "--tls", "x"], "--tls secures the link between hosts: give --address and --peers too"),
    (["certs", "out", "--hosts", "ca"], "--hosts: ca: a host name is letters"),
])
def test_tls_options_that_cannot_work_are_refused_before_anything_starts(tmp_path, command, message):
    done = subprocess.run([sys.executable, "-m", "cassl.cli", *command], capture_output=True, text=True, timeout=60,
                          cwd=tmp_path)
    assert done.returncode == 2 and done.stderr.strip().splitlines()[-1].startswith(f"error: {message}")
    assert not (tmp_path / "out").exists()
