<launch>
  <!-- The thesis's EMG teleoperation of the elbow: Trigno driver + bento_trigno (+ the arm driver).
       roslaunch bento_teleop emg_control.launch sim:=true                (all emulated)
       roslaunch bento_teleop emg_control.launch host:=192.168.1.20       (lab hardware)
       roslaunch bento_teleop emg_control.launch sim:=true arm:=false     (no arm driver) -->
  <arg name="sim" default="false" doc="emulate the Trigno base station and the servo bus"/>
  <arg name="arm" default="true" doc="also start the Bento Arm driver (bento_arm.launch)"/>
  <arg name="host" default="127.0.0.1" doc="Trigno Control Utility host (ignored with sim:=true)"/>
  <arg name="config" default="$(find bento_teleop)/config/bento_trigno.yaml" doc="bento_trigno preset"/>
  <arg name="save_file" default="" doc="where ~save_config writes the tuned mapping (empty: config)"/>

  <include file="$(find delsys_trigno)/launch/trigno.launch">
    <arg name="sim" value="$(arg sim)"/>
    <arg name="host" value="$(arg host)"/>
  </include>

  <include file="$(find bento_teleop)/launch/bento_trigno.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="save_file" value="$(arg save_file)"/>
  </include>

  <include if="$(arg arm)" file="$(find bento_controller)/launch/bento_arm.launch">
    <arg name="sim" value="$(arg sim)"/>
  </include>
</launch>
