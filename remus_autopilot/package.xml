<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>remus_autopilot</name>
  <version>0.1.0</version>
  <description>Line-of-sight guidance, sliding-mode heading control and fuzzy obstacle avoidance (Fodrea 2002, Chapters III-IV) and the autopilot node.</description>
  <maintainer email="dev@remus-sim.invalid">remus-sim developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>remus_msgs_py</exec_depend>
  <exec_depend>remus_dynamics</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
