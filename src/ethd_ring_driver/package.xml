<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ethd_ring_driver</name>
  <version>0.1.0</version>
  <description>Ring driver: layout and IR sensor model of the 16 proximity sensors, sim and serial backends, node.</description>
  <maintainer email="ethd-maintainers@example.org">ETHD maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>ethd_msgs</exec_depend>
  <exec_depend>ethd_device</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-serial</exec_depend>

  <exec_depend>ethd_ros</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
