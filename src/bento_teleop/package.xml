<?xml version="1.0"?>
<package format="3">
  <name>bento_teleop</name>
  <version>0.1.0</version>
  <description>Teleoperation of the Bento Arm: EMG (Delsys Trigno or Thalmic Myo) to proportional joint velocities (bento_trigno) and data-glove angles to joint positions (bento_cyberglove), with their presets, online tuning and launch files.</description>
  <maintainer email="bento-lfd@users.noreply.github.com">Bento Arm LfD maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>dynamic_reconfigure</depend>
  <exec_depend>bento_common</exec_depend>
  <exec_depend>bento_controller</exec_depend>
  <exec_depend>delsys_trigno</exec_depend>
  <exec_depend>cyberglove</exec_depend>
  <exec_depend>myo_ros</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
