<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>remus_mission</name>
  <version>0.1.0</version>
  <description>Scenarios, the in-process runner, the mission node, recorder, replay and the remus-sim command line.</description>
  <maintainer email="dev@remus-sim.invalid">remus-sim developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>remus_msgs_py</exec_depend>
  <exec_depend>remus_dynamics</exec_depend>
  <exec_depend>remus_sonar</exec_depend>
  <exec_depend>remus_autopilot</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <!-- test/test_sim_launch.py (launch_testing; sim.launch.py needs launch_ros at run time) -->
  <test_depend>ament_index_python</test_depend>
  <test_depend>launch</test_depend>
  <test_depend>launch_ros</test_depend>
  <test_depend>launch_testing</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
