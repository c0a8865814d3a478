"""A graph split across hosts: choosing this host's nodes, the link's addresses, and its DDS environment."""

import argparse
import subprocess
import sys
from pathlib import Path

import pytest

from cassl.errors import ConfigError
from cassl.launch.graph import load_graph
from cassl.launch.robots import with_robots
from cassl.launch.split import host_link, host_part
from cassl.ros_env import HostLink, ros_environment

GRAPH = Path(__file__).resolve().parents[2] / "config" / "graphs" / "cassl.yaml"


def names(graph) -> list[str]:
    return [n.name for n in graph.nodes]


def test_nodes_are_chosen_by_graph_name_or_registered_node_and_keep_the_graphs_order():
    graph = with_robots(load_graph(GRAPH), 2)
    assert names(host_part(graph, ["sim_world"], None)) == ["sim_world_0", "sim_world_1"]
    assert names(host_part(graph, ["sim_world_1"], None)) == ["sim_world_1"]
    assert names(host_part(graph, None, ["sim_world"])) == ["recorder", "perception_0", "perception_1", "planner_0",
                                                            "planner_1", "policy_server", "orchestrator"]
    assert host_part(graph, None, None) is graph


@pytest.mark.parametrize("nodes, skip, message", [
    (["sim"], None, r"no node sim in the graph \(its nodes: recorder, sim_world,"),
    (["sim_world"], ["recorder"], "give one of them"),
    (None, ["recorder", "sim_world", "perception", "planner", "policy_server", "orchestrator"], "leaves no node"),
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
        host_link(argparse.Namespace(address="127.0.0.1", peers=None))
    assert host_link(argparse.Namespace(address=None, peers=None)) is None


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
