<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypenamespace="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>control_msgs</name>
  <version>5.8.0</version>
  <description>
    The part of ros-controls/control_msgs (branch jazzy, 5.8.0) that a Fetch's arm and gripper drivers speak:
    FollowJointTrajectory and GripperCommand with the messages they use. Same names, fields and types as
    upstream, so the same RIHS01 type hashes: built here because no PyPI wheel ships control_msgs. On a
    machine with ROS's own control_msgs, use that one.
  </description>
  <maintainer email="cassl@example.org">CASSL developers</maintainer>
  <license>BSD-3-Clause</license>
  <url type="repository">https://github.com/ros-controls/control_msgs</url>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>action_msgs</depend>
  <depend>builtin_interfaces</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <depend>trajectory_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
