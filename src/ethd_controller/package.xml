<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ethd_controller</name>
  <version>0.1.0</version>
  <description>ETHD controller: the switch law (eqs 1-8) and the smooth law (eqs 9-10), node.</description>
  <maintainer email="ethd-maintainers@example.org">ETHD maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>ethd_msgs</exec_depend>
  <exec_depend>ethd_device</exec_depend>
  <exec_depend>ethd_estimator</exec_depend>
  <exec_depend>ethd_virtual_env</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <exec_depend>ethd_ros</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
