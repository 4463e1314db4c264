<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ethd_bag</name>
  <version>0.1.0</version>
  <description>ETHD bags (pure, no rclpy): the topic/column schema, rosbags typestore with ethd_msgs, bag reader, writer, split writer.</description>
  <maintainer email="ethd-maintainers@example.org">ETHD maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ethd_msgs</exec_depend>
  <exec_depend>ethd_device</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- and rosbags, from pip (see the README) -->
  <exec_depend>ament_index_python</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
