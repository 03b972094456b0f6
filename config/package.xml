<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>dp_config</name>
  <version>0.1.0</version>
  <description>Configuration of the DP simulator: vessel, thrusters, sensors, controllers, scenarios and node parameter files (YAML, every number with its unit and source), installed once into share/dp_config/.</description>
  <maintainer email="maintainers@example.com">DP simulator maintainers</maintainer>
  <license>MIT</license>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
