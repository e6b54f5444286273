<launch>
  <!-- EMG teleoperation of the elbow from a Thalmic Myo (the thesis's Chapter 5 placement: pod 3 over
       the biceps, pod 8 over the triceps): myo_raw + bento_trigno on config/bento_myo.yaml (+ the arm).
       roslaunch bento_teleop myo_control.launch sim:=true                (all emulated)
       roslaunch bento_teleop myo_control.launch port:=/dev/ttyACM0       (lab hardware) -->
  <arg name="sim" default="false" doc="emulate the Myo (and its BLED112 dongle) and the servo bus"/>
  <arg name="arm" default="true" doc="also start the Bento Arm driver (bento_arm.launch)"/>
  <arg name="port" default="" doc="the BLED112's serial device; empty: auto-detect"/>
  <arg name="mac" default="" doc="the armband's address; empty: the first Myo advertising"/>
  <arg name="config" default="$(find bento_teleop)/config/bento_myo.yaml" doc="bento_trigno preset"/>
  <arg name="save_file" default="" doc="where ~save_config writes the tuned mapping (empty: config)"/>

  <include file="$(find myo_ros)/launch/myo.launch">
    <arg name="sim" value="$(arg sim)"/>
    <arg name="port" value="$(arg port)"/>
    <arg name="mac" value="$(arg mac)"/>
    <arg name="emg_mode" value="raw"/>
  </include>

  <include file="$(find bento_teleop)/launch/bento_trigno.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="save_file" value="$(arg save_file)"/>
  </include>

  <include if="$(arg arm)" file="$(find bento_controller)/launch/bento_arm.launch">
    <arg name="sim" value="$(arg sim)"/>
  </include>
</launch>
