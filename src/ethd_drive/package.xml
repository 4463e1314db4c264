<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ethd_drive</name>
  <version>0.1.0</version>
  <description>The motors of a real device: CiA 402 drives over CANopen (canopen, python-can) or ros2_control's interfaces, the device file, calibration, and emulated drives for testing without hardware.</description>
  <maintainer email="ethd-maintainers@example.org">ETHD maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>ethd_msgs</exec_depend>
  <exec_depend>ethd_device</exec_depend>
  <exec_depend>ethd_ros</exec_depend>
  <exec_depend>ethd_sim</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-can</exec_depend>
  <exec_depend>python3-canopen</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
