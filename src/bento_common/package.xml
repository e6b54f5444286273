<?xml version="1.0"?>
<package format="3">
  <name>bento_common</name>
  <version>0.1.0</version>
  <description>The stack's shared base: configuration validation and schema atoms, diagnostics built the same way by every driver, the sample clock, atomic output files, one main() and one set of exit statuses for every node, a private roscore and roslaunch children, and test helpers (waiting on positive evidence, launch files as roslaunch reads them).</description>
  <maintainer email="bento-lfd@users.noreply.github.com">Bento Arm LfD maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-jsonschema</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <test_depend>python3-pytest</test_depend>
</package>
