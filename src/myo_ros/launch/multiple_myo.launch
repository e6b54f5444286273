<launch>
  <!-- Two Myo armbands, each on its own BLED112 (one dongle cannot carry two armbands' full-rate
       EMG), each in its own namespace: /<ns>/myo_emg, /<ns>/myo_imu, ... More armbands: copy a
       group. sim:=true gives each its own emulated dongle and armband. -->
  <arg name="sim" default="false"/>
  <arg name="emg_mode" default="raw"/>
  <arg name="first_ns" default="myo_left" doc="namespace of the first armband's topics"/>
  <arg name="first_port" default="/dev/ttyACM0"/>
  <arg name="first_mac" default="" doc="the first armband's address; empty: the first Myo advertising"/>
  <arg name="second_ns" default="myo_right"/>
  <arg name="second_port" default="/dev/ttyACM1"/>
  <arg name="second_mac" default=""/>
  <arg name="config" default="$(find myo_ros)/config/myo_raw.yaml"/>
  <arg name="sim_config" default="$(find myo_ros)/config/myo_sim.yaml"/>
  <arg name="output" default="screen"/>

  <group ns="$(arg first_ns)">
    <include file="$(find myo_ros)/launch/myo.launch">
      <arg name="sim" value="$(arg sim)"/>
      <arg name="port" value="$(arg first_port)"/>
      <arg name="mac" value="$(arg first_mac)"/>
      <arg name="emg_mode" value="$(arg emg_mode)"/>
      <arg name="config" value="$(arg config)"/>
      <arg name="sim_config" value="$(arg sim_config)"/>
      <arg name="sim_address" value="FA:3A:9A:16:C4:12"/>
      <arg name="output" value="$(arg output)"/>
    </include>
  </group>

  <group ns="$(arg second_ns)">
    <include file="$(find myo_ros)/launch/myo.launch">
      <arg name="sim" value="$(arg sim)"/>
      <arg name="port" value="$(arg second_port)"/>
      <arg name="mac" value="$(arg second_mac)"/>
      <arg name="emg_mode" value="$(arg emg_mode)"/>
      <arg name="config" value="$(arg config)"/>
      <arg name="sim_config" value="$(arg sim_config)"/>
      <arg name="sim_address" value="E4:1C:0B:5D:27:C8"/>
      <arg name="output" value="$(arg output)"/>
    </include>
  </group>
</launch>
