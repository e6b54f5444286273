<launch>
  <!-- One Myo armband; sim:=true also starts an emulated dongle and armband and connects to it. -->
  <arg name="sim" default="false" doc="run myo_sim and connect to its pseudo-terminal"/>
  <arg name="port" default="" doc="the BLED112's serial device; empty: auto-detect USB 2458:0001"/>
  <arg name="mac" default="" doc="the armband's address; empty: the first Myo advertising"/>
  <arg name="emg_mode" default="raw" doc="raw | filtered | preprocessed"/>
  <arg name="emg_topic" default="myo_emg"/>
  <arg name="imu_topic" default="myo_imu"/>
  <arg name="arm_topic" default="myo_arm"/>
  <arg name="gest_topic" default="myo_gest"/>
  <arg name="config" default="$(find myo_ros)/config/myo_raw.yaml" doc="myo_raw preset"/>
  <arg name="sim_config" default="$(find myo_ros)/config/myo_sim.yaml" doc="emulator preset"/>
  <arg name="signal" default="synthetic" doc="emulator signal: synthetic, file or counter"/>
  <arg name="signal_file" default="" doc="emulator EMG file for signal:=file"/>
  <arg name="_signal_file" value="$(eval arg('signal_file') if arg('signal_file')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('signal_file'))"/>
  <arg name="sim_address" default="FA:3A:9A:16:C4:12" doc="the emulated armband's address"/>
  <arg name="output" default="screen"/>

  <node if="$(arg sim)" pkg="myo_ros" type="myo_sim" name="myo_sim" output="$(arg output)" clear_params="true">
    <rosparam command="load" file="$(arg sim_config)"/>
    <param name="signal" value="$(arg signal)"/>
    <param name="signal_file" value="$(arg _signal_file)"/>
    <param name="address" value="$(arg sim_address)"/>
  </node>

  <node pkg="myo_ros" type="myo_raw" name="myo_raw" output="$(arg output)" required="true"
        clear_params="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="port" value="$(arg port)"/>
    <param name="mac" value="$(arg mac)"/>
    <param name="emg_mode" value="$(arg emg_mode)"/>
    <param name="emg_topic" value="$(arg emg_topic)"/>
    <param name="imu_topic" value="$(arg imu_topic)"/>
    <param name="arm_topic" value="$(arg arm_topic)"/>
    <param name="gest_topic" value="$(arg gest_topic)"/>
    <param if="$(arg sim)" name="port_param" value="myo_sim/device"/>
  </node>
</launch>
