"""`cassl watch`: a process that joins a graph by its domain id and prints one line per trial record."""

import subprocess
import sys

import pytest

pytest.importorskip("rclpy")
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402

from cassl_base.codes import TRIALS_TOPIC  # noqa: E402
from cassl_msgs.msg import GraspTrial  # noqa: E402


def test_watch_prints_each_trial_of_the_graph_on_its_domain(ros_env, ros_node, spin_until):
    watch = subprocess.Popen([sys.executable, "-m", "cassl.cli", "watch", "--domain-id", ros_env["ROS_DOMAIN_ID"],
                              "--count", "2"], env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        publisher = ros_node.create_publisher(GraspTrial, TRIALS_TOPIC,
                                              QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        assert spin_until(ros_node, lambda: ros_node.count_subscribers(TRIALS_TOPIC) > 0, 30)
        spin_until(ros_node, lambda: False, 1.0)
        first = GraspTrial(trial_id=7, session="quick", phase=GraspTrial.PHASE_CURRICULUM, stage=2, object_id="mug",
                           outcome=GraspTrial.OUTCOME_SUCCESS, success=True, robot="/robot_1", total_time=0.5)
        first.controls.force = 30.0
        second = GraspTrial(trial_id=8, session="quick", object_id="box", outcome=GraspTrial.OUTCOME_SLIPPED,
                            failure_detail="object lost during lift")
        for msg in (first, second):
            publisher.publish(msg)
        out, _ = watch.communicate(timeout=30)
    finally:
        if watch.poll() is None:
            watch.kill()
    assert watch.returncode == 0, out
    lines = out.splitlines()
    assert lines[0] == f"watching {TRIALS_TOPIC} on ROS_DOMAIN_ID {ros_env['ROS_DOMAIN_ID']} (Ctrl-C to leave)"
    assert lines[1].startswith("trial 7 [quick, curriculum, stage 2] on /robot_1: mug success; theta 0 deg")
    assert "force 30 N; 0.50 s" in lines[1]
    assert lines[2].startswith("trial 8 [quick, sensitivity, stage 0]: box slipped (object lost during lift);")
