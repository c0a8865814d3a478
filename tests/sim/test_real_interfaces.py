"""The sim with its sim-only services off, as a real robot stands in the graph: no /sim/scene and no
guarded_move of its own; the guarded_move node (cassl.guarded) stops the arm on the sim's wrist_wrench, on
the table and on a box, through the sim's control_msgs arm as it would through a Fetch's, and passes the
arm controller's reason for a bad trajectory on."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("rclpy")

from geometry_msgs.msg import Pose  # noqa: E402
from rclpy.action import ActionClient  # noqa: E402
from test_nodes import CONFIG, _box_grasp_joints, _call_action, _trajectory  # noqa: E402

from cassl.guarded.contact import ContactConfig, ContactWatch, on_table  # noqa: E402
from cassl_base import description as rd  # noqa: E402
from cassl_base.workcell import TABLE_HEIGHT  # noqa: E402
from cassl_msgs.action import ExecuteTrajectory  # noqa: E402
from cassl_msgs.srv import SceneCommand  # noqa: E402
from cassl_planner.chain import tcp_chain  # noqa: E402
from control_msgs.action import FollowJointTrajectory  # noqa: E402


def test_the_contact_watch_stops_on_a_change_from_its_baseline_and_the_table_by_the_fingertips():
    watch = ContactWatch(ContactConfig(force=15.0, baseline_samples=3))
    offset = np.array([0.0, 2.0, -9.0])  # a sensor's offset and the hand's weight
    assert not any(watch.update(offset + d) for d in ([0.1, 0, 0], [-0.1, 0, 0], [0, 0, 0]))  # the baseline
    assert not watch.update(offset + [0, 0, 14.0]) and not watch.update([np.nan, 0, 0])
    assert watch.update(offset + [0, 9.0, 12.0])  # 15 N from the baseline, in any direction
    down = np.array([0.0, 0.0, -1.0])
    assert on_table([0.6, 0.0, TABLE_HEIGHT + 0.02], down, TABLE_HEIGHT)  # tips 1.5 cm below the TCP: 5 mm up
    assert not on_table([0.6, 0.0, TABLE_HEIGHT + 0.05], down, TABLE_HEIGHT)
    assert ContactConfig(force=0).check()


def _tips_height(state) -> float:
    names = list(state.name)
    position, rotation = tcp_chain().pose(np.array([state.position[names.index(j)] for j in rd.ARM_JOINTS]))
    return float(position[2] + rd.TCP_TIP_REACH * rotation[2, 0])


def test_the_guarded_move_node_stops_the_sims_arm_on_the_table_and_on_a_box(start_node, ros_node, spin_until):
    start_node("sim_world", CONFIG, parameters={"sim_services": False, "camera_rate": 2.0})
    start_node("guarded_move")
    arm = ActionClient(ros_node, FollowJointTrajectory, "/arm_controller/follow_joint_trajectory")
    guarded = ActionClient(ros_node, ExecuteTrajectory, "/guarded_move")
    placement = ros_node.create_client(SceneCommand, "/placement")
    assert arm.wait_for_server(timeout_sec=30) and guarded.wait_for_server(timeout_sec=30)
    assert placement.wait_for_service(timeout_sec=10)
    services = {name for name, _ in ros_node.get_service_names_and_types()}
    assert "/sim/scene" not in services
    assert ros_node.count_publishers("/wrist_wrench") == 1

    q_pre, q_low = _box_grasp_joints()  # 12 cm above, and at, the table over (0.63, 0), hand down
    # 4 cm/s: the stop comes a wrench period and a cancel later (about 0.1 s here; on a real arm, its
    # controller's), and the arm keeps going meanwhile
    down = ExecuteTrajectory.Goal(trajectory=_trajectory([(0.0, q_pre), (3.0, q_low)]), stop_on_contact=True)
    for box in (False, True):
        to_pre = _call_action(ros_node, spin_until, arm, FollowJointTrajectory.Goal(
            trajectory=_trajectory([(2.0, q_pre)])))
        assert to_pre.error_code == FollowJointTrajectory.Result.SUCCESSFUL, to_pre.error_string
        if box:  # off to one side, under a fingertip (a box under the TCP fits between the open fingers)
            pose = Pose()
            pose.position.x, pose.position.y, pose.orientation.w = 0.63, 0.06, 1.0
            place = SceneCommand.Request(command=SceneCommand.Request.PLACE, object_ids=["box_10x05x05"], poses=[pose])
            assert spin_until.call(ros_node, placement, place, 20).success
        stopped = _call_action(ros_node, spin_until, guarded, down)
        assert (stopped.error_code, stopped.message, stopped.contact) == (0, "stopped on contact", True)
        tips = _tips_height(stopped.final_state)
        if box:  # on the box (5 cm; the fingertip near its edge can tip it): not the table
            assert stopped.touched == [] and tips > TABLE_HEIGHT + 0.02, tips
        else:
            assert stopped.touched == ["table"] and abs(tips - TABLE_HEIGHT) < 0.01, tips

    bad = [_trajectory([(1.0, q_pre)]), _trajectory([(1.0, [float("nan")] * 7)])]  # a joint missing, NaN
    bad[0].joint_names[0] = "no_such_joint"
    for trajectory in bad:  # the arm controller's reason comes back; the node keeps serving
        refused = _call_action(ros_node, spin_until, guarded, ExecuteTrajectory.Goal(trajectory=trajectory,
                                                                                    stop_on_contact=True))
        assert refused.error_code == ExecuteTrajectory.Goal.ERROR_INVALID_TRAJECTORY and refused.message, refused
