"""The robot model's transforms (cassl_base.urdf) and the robot_state node that publishes them on /tf."""

import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from cassl_base import description as rd
from cassl_base.transforms import quaternion_matrix
from cassl_base.urdf import urdf_joints
from cassl_planner.chain import tcp_chain
from tf2_msgs.msg import TFMessage

Q = (0.3, -0.5, 0.2, 1.1, -0.4, 0.9, 0.6)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _compose(transforms: dict[str, tuple[str, np.ndarray]], link: str) -> np.ndarray:
    """base_link -> link from child -> (parent, 4x4)."""
    t = np.eye(4)
    while link != rd.BASE_FRAME:
        link, step = transforms[link]
        t = step @ t
    return t


def test_the_joint_transforms_reach_the_tcp_and_camera_where_the_planner_and_description_do():
    joints = urdf_joints(rd.urdf(include_head=True))
    positions = dict(zip(rd.ARM_JOINTS, Q))
    transforms = {j.child: (j.parent, j.transform(positions.get(j.name, 0.0))) for j in joints}
    pos, rot = tcp_chain().pose(Q)
    tcp = _compose(transforms, rd.TCP_FRAME)
    assert np.allclose(tcp[:3, 3], pos) and np.allclose(tcp[:3, :3], rot)
    cam_pos, cam_rot = rd.camera_pose()
    camera = _compose(transforms, rd.CAMERA_FRAME)
    assert np.allclose(camera[:3, 3], cam_pos) and np.allclose(camera[:3, :3], cam_rot)


def test_a_prismatic_joint_slides_and_an_unsupported_one_is_named():
    urdf = ('<robot name="r"><link name="a"/><link name="b"/><joint name="lift" type="prismatic">'
            '<parent link="a"/><child link="b"/><origin xyz="0 0 1"/><axis xyz="0 0 2"/></joint></robot>')
    (lift,) = urdf_joints(urdf)
    assert np.allclose(lift.transform(0.25)[:3, 3], [0, 0, 1.25])
    with pytest.raises(ValueError, match="joint 'lift' is floating"):
        urdf_joints(urdf.replace("prismatic", "floating"))


def test_robot_state_publishes_the_model_and_the_links_of_each_new_joint_state(start_node, ros_node, spin_until):
    got: dict[str, list] = {"tf": [], "tf_static": [], "robot_description": []}
    ros_node.create_subscription(TFMessage, "tf", got["tf"].append, 10)
    ros_node.create_subscription(TFMessage, "tf_static", got["tf_static"].append, LATCHED)
    ros_node.create_subscription(String, "robot_description", got["robot_description"].append, LATCHED)
    joints = ros_node.create_publisher(JointState, "joint_states", 10)
    start_node("robot_state")
    assert spin_until(ros_node, lambda: got["tf_static"] and got["robot_description"]
                      and joints.get_subscription_count(), 30)
    assert got["robot_description"][0].data == rd.urdf(include_head=True)
    static = {t.child_frame_id: t for t in got["tf_static"][0].transforms}
    assert rd.CAMERA_FRAME in static and rd.TCP_FRAME in static
    msg = JointState(name=list(rd.ARM_JOINTS), position=list(Q))
    msg.header.stamp.sec = 42
    for _ in range(5):  # the same state again is not sent again within the keep-alive
        joints.publish(msg)
    assert spin_until(ros_node, lambda: got["tf"], 10)
    spin_until(ros_node, lambda: len(got["tf"]) > 1, 0.5)
    assert len(got["tf"]) == 1
    moving = {t.child_frame_id: t for t in got["tf"][0].transforms}
    assert len(moving) == len(rd.ARM_JOINTS) and all(t.header.stamp.sec == 42 for t in moving.values())
    transforms = {t.child_frame_id: (t.header.frame_id, _matrix(t)) for t in [*static.values(), *moving.values()]}
    pos, rot = tcp_chain().pose(Q)
    tcp = _compose(transforms, rd.TCP_FRAME)
    assert np.allclose(tcp[:3, 3], pos, atol=1e-9) and np.allclose(tcp[:3, :3], rot, atol=1e-9)


def _matrix(t) -> np.ndarray:
    m = np.eye(4)
    r, p = t.transform.rotation, t.transform.translation
    m[:3, :3], m[:3, 3] = quaternion_matrix((r.x, r.y, r.z, r.w)), (p.x, p.y, p.z)
    return m


def test_robot_state_sends_changed_states_at_most_publish_frequency_times_a_second(start_node, ros_node,
                                                                                  spin_until):
    tf: list[TFMessage] = []
    ros_node.create_subscription(TFMessage, "tf", tf.append, 50)
    joints = ros_node.create_publisher(JointState, "joint_states", 50)
    start_node("robot_state", parameters={"publish_frequency": 0.2})
    assert spin_until(ros_node, lambda: joints.get_subscription_count(), 30)
    for i in range(20):  # every state another one
        joints.publish(JointState(name=list(rd.ARM_JOINTS), position=[0.01 * i] * len(rd.ARM_JOINTS)))
    assert spin_until(ros_node, lambda: tf, 10)
    spin_until(ros_node, lambda: len(tf) > 1, 1.0)
    assert len(tf) == 1, f"{len(tf)} /tf messages for 20 joint states in well under 5 s"
