<?xml version="1.0"?>
<package format="3">
  <name>bento_lfd_tests</name>
  <version>0.1.0</version>
  <description>Cross-package tests of the Bento Arm LfD stack: rostests of whole pipelines, recorded bag fixtures and benchmarks.</description>
  <maintainer email="bento-lfd@users.noreply.github.com">Bento Arm LfD maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>bento_common</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>roslib</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>dynamic_reconfigure</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>bento_controller</exec_depend>
  <exec_depend>delsys_trigno</exec_depend>
  <exec_depend>myo_ros</exec_depend>
  <exec_depend>cyberglove</exec_depend>
  <exec_depend>acrl_lfd</exec_depend>
  <test_depend>rostest</test_depend>
</package>
