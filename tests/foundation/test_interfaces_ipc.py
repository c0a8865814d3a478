"""cassl_msgs messages, a service and an action between two processes over DDS."""

import signal

import pytest
from ipc_peer import start_peer
from rclpy.action import ActionClient
from trajectory_msgs.msg import JointTrajectoryPoint

from cassl_msgs.action import ExecuteTrajectory
from cassl_msgs.msg import GraspControls, GraspTrial
from cassl_msgs.srv import GetGraspPolicy


@pytest.fixture
def peer(ros_env, tmp_path):
    process = start_peer(ros_env, tmp_path / "peer.log")
    yield process
    process.send_signal(signal.SIGINT)
    try:
        assert process.wait(30) == 0, (tmp_path / "peer.log").read_text()
    finally:
        if process.poll() is None:  # leave no peer in a domain a later test reuses
            process.kill()


def test_topic_service_and_action_across_processes(peer, ros_node, spin_until):
    received: list[GraspTrial] = []
    trials = ros_node.create_subscription(GraspTrial, "/ipc/trials", received.append, 10)
    controls = ros_node.create_publisher(GraspControls, "/ipc/controls", 10)
    # matched both ways (the peer's trials publisher with this subscription, not only seen in the graph):
    # a reply published before its writer matched this reader is lost
    assert spin_until(ros_node, lambda: controls.get_subscription_count() > 0 and trials.get_publisher_count() > 0)

    sent = [GraspControls(theta=0.1 * i, force=20.0 + 10 * i, mode=i % 3, bins=[i, 0, 0, 0, 0, 0]) for i in range(4)]
    for msg in sent:
        controls.publish(msg)
    assert spin_until(ros_node, lambda: len(received) == len(sent))
    assert [t.trial_id for t in received] == [0, 1, 2, 3]
    assert [t.controls.theta for t in received] == pytest.approx([m.theta for m in sent])
    assert [t.success for t in received] == [False, False, True, True]

    client = ros_node.create_client(GetGraspPolicy, "/ipc/policy")
    assert client.wait_for_service(timeout_sec=10)
    request = GetGraspPolicy.Request()
    request.object.bbox.x_offset, request.object.bbox.width = 100, 40
    request.object.bbox.y_offset, request.object.bbox.height = 50, 20
    answer = spin_until.call(ros_node, client, request)  # idempotent: sent again if the first answer is lost
    assert (answer.patch_x, answer.patch_y) == (120, 60)
    assert answer.controls.mode == GraspControls.MODE_WIDE

    action = ActionClient(ros_node, ExecuteTrajectory, "/ipc/arm")
    assert action.wait_for_server(timeout_sec=10)
    feedback: list[ExecuteTrajectory.Feedback] = []
    goal = ExecuteTrajectory.Goal(stop_on_contact=True)
    goal.trajectory.points = [JointTrajectoryPoint(positions=[0.1 * k] * 7) for k in range(3)]
    sent_goal = action.send_goal_async(goal, feedback_callback=lambda m: feedback.append(m.feedback))
    assert spin_until(ros_node, sent_goal.done)
    assert sent_goal.result().accepted
    result = sent_goal.result().get_result_async()
    assert spin_until(ros_node, result.done)
    answer = result.result().result
    assert answer.contact and list(answer.touched) == ["table"] and answer.message == "3 points"
    assert [f.progress for f in feedback] == pytest.approx([0.5, 1.0])
