<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ethd_bringup</name>
  <version>0.1.0</version>
  <description>ETHD bring-up: the node table, parameter files, process start/stop, the graph runner, experiment running, the composed runner, the launch file.</description>
  <maintainer email="ethd-maintainers@example.org">ETHD maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ethd_device</exec_depend>
  <exec_depend>ethd_ros</exec_depend>
  <exec_depend>ethd_bag</exec_depend>
  <exec_depend>ethd_analysis</exec_depend>
  <exec_depend>ethd_sim</exec_depend>
  <exec_depend>ethd_ring_driver</exec_depend>
  <exec_depend>ethd_estimator</exec_depend>
  <exec_depend>ethd_virtual_env</exec_depend>
  <exec_depend>ethd_controller</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <!-- also starts ethd_tools' recorder executable by name (not declared here: ethd_tools
       depends on this package) -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
