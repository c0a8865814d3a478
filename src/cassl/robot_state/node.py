"""`robot_state`: the robot model on /robot_description and its links on /tf and /tf_static, as ROS's
robot_state_publisher does, for viewers (Foxglove's 3-D panel, RViz) and bags.

Publishes `robot_description` (std_msgs/String, the URDF of cassl_base.description, transient local) and
`tf_static` (every fixed joint, transient local, stamped 0: static transforms hold at every time) once, and
on `tf` the moving joints of a `joint_states` message (stamped with it) whose positions differ from the
last ones sent, at most `publish_frequency` times a second (20 Hz, robot_state_publisher's default), or
`keepalive` s after them (the arm at rest between goals sends almost nothing).
`frame_prefix` is put before every frame id (several robots in one viewer). Topics are relative, so a robot's
namespace holds its own.
"""

from __future__ import annotations

import time

from builtin_interfaces.msg import Time
from geometry_msgs.msg import TransformStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from cassl_base import description as rd
from cassl_base.errors import ConfigError
from cassl_base.grasp_pose import rotation_to_quaternion
from cassl_base.urdf import UrdfJoint, urdf_joints
from tf2_msgs.msg import TFMessage

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def transform_msg(joint: UrdfJoint, position: float, prefix: str, stamp) -> TransformStamped:
    """The joint's parent -> child transform at `position` as a TransformStamped."""
    t = joint.transform(position)
    msg = TransformStamped()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp, prefix + joint.parent, prefix + joint.child
    msg.transform.translation.x, msg.transform.translation.y, msg.transform.translation.z = (float(v) for v in t[:3, 3])
    r = msg.transform.rotation
    r.x, r.y, r.z, r.w = rotation_to_quaternion(t[:3, :3])
    return msg


class RobotStateNode(Node):
    """Publishes the robot model and the transforms of its links from the joint states."""

    single_threaded = True  # every callback in the default group, one at a time: one thread serves them as well

    def __init__(self, **kwargs) -> None:
        super().__init__("robot_state", **kwargs)
        self.prefix = str(self.declare_parameter("frame_prefix", "").value)
        self.keepalive = float(self.declare_parameter("keepalive", 1.0).value)
        frequency = float(self.declare_parameter("publish_frequency", 20.0).value)
        if not self.keepalive > 0 or not frequency > 0:
            raise ConfigError("robot_state: keepalive and publish_frequency must be > 0")
        self.period = 1.0 / frequency
        description = rd.urdf(include_head=True)
        joints = urdf_joints(description)
        self.moving = {j.name: j for j in joints if j.axis is not None}
        self.create_publisher(String, "robot_description", LATCHED).publish(String(data=description))
        static = TFMessage(transforms=[transform_msg(j, 0.0, self.prefix, Time())
                                       for j in joints if j.axis is None])
        self.create_publisher(TFMessage, "tf_static", LATCHED).publish(static)
        self.tf_pub = self.create_publisher(TFMessage, "tf", 10)
        self.last: tuple[tuple[str, ...], tuple[float, ...]] | None = None
        self.last_sent = -float("inf")
        self.create_subscription(JointState, "joint_states", self._on_joints, 10)

    def _on_joints(self, msg: JointState) -> None:
        state = (tuple(msg.name), tuple(msg.position))
        now = time.monotonic()
        since = now - self.last_sent
        if since < self.period or (state == self.last and since < self.keepalive):
            return  # a changed state dropped here goes out with the next message after the period
        self.last, self.last_sent = state, now
        self.tf_pub.publish(TFMessage(transforms=[
            transform_msg(self.moving[name], position, self.prefix, msg.header.stamp)
            for name, position in zip(msg.name, msg.position) if name in self.moving]))
