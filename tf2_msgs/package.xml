<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypenamespace="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tf2_msgs</name>
  <version>0.36.0</version>
  <description>
    The messages of ros2/geometry2's tf2_msgs (branch jazzy): TFMessage, what /tf and /tf_static carry, and
    TF2Error. Same names, fields and types as upstream, so the same RIHS01 type hashes: built here because no
    PyPI wheel ships tf2_msgs. Upstream's services (FrameGraph, LookupTransform) are left out: nothing here
    serves them. On a machine with ROS's own tf2_msgs, use that one.
  </description>
  <maintainer email="cassl@example.org">CASSL developers</maintainer>
  <license>BSD-3-Clause</license>
  <url type="repository">https://github.com/ros2/geometry2</url>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>builtin_interfaces</depend>
  <depend>geometry_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
