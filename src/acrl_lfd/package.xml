<?xml version="1.0"?>
<package format="3">
  <name>acrl_lfd</name>
  <version>0.1.0</version>
  <description>Learning from demonstration for the Bento Arm: tile coding, the actor-critic (ACRL) learner, TD(lambda) general value functions, EMG features, and the record, learn and deploy phases.</description>
  <maintainer email="bento-lfd@users.noreply.github.com">Bento Arm LfD maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>bento_common</exec_depend>
  <exec_depend>bento_controller</exec_depend>
  <exec_depend>bento_teleop</exec_depend>
  <exec_depend>delsys_trigno</exec_depend>
  <exec_depend>cyberglove</exec_depend>
  <exec_depend>genpy</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>cv_bridge</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>myo_ros</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>python3-distributed</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
