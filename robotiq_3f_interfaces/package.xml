<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypenamespace="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>robotiq_3f_interfaces</name>
  <version>0.0.1</version>
  <description>
    The part of the ROS 2 Robotiq 3-finger driver's interfaces (PeterMitrano/ros2_robotiq_3f_gripper,
    robotiq_3f_interfaces 0.0.1) that the graph uses: the grasping-mode service and the status topic. Same
    names, fields and types as upstream, so the same type hashes; built here because no wheel ships them.
  </description>
  <maintainer email="cassl@example.org">CASSL developers</maintainer>
  <license>BSD-3-Clause</license>
  <url type="repository">https://github.com/PeterMitrano/ros2_robotiq_3f_gripper</url>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>std_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
