<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ugv_ps_planner</name>
  <version>0.1.0</version>
  <description>Chebyshev pseudospectral minimum-time planner for differential-drive UGVs: receding-horizon re-solves with CasADi and IPOPT, hard time-indexed avoidance of moving obstacles, dense (between-node) collision verification.</description>
  <maintainer email="dev@ugv-ps-planner.invalid">ugv_ps_planner developers</maintainer>
  <license>Apache-2.0</license>

  <!-- Exactly what ugv_ps_planner/ros/ imports (test/test_layering.py checks it). -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-shapely</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <!-- casadi and rosbags have no rosdep keys: they come from PyPI (setup.py). -->

  <test_depend>ament_copyright</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>ament_xmllint</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
