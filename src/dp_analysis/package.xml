<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>dp_analysis</name>
  <version>0.1.0</version>
  <description>Analysis of DP simulator runs: reads rosbag2 MCAP bags with rosbags (no rclpy) and writes figures, metrics.json and a report (dp-analyze).</description>
  <maintainer email="maintainers@example.com">DP simulator maintainers</maintainer>
  <license>MIT</license>

  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>dp_core</exec_depend>
  <!-- frame ids and duck-typed message readers (dp_interfaces.frames imports no rclpy) -->
  <exec_depend>dp_interfaces</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
