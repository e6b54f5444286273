<launch>
  <!-- The Trigno node; sim:=true also starts the emulated base station on this machine. Each node's
       namespace is cleared first, so a key removed from a configuration is not left from an earlier launch. -->
  <arg name="sim" default="false" doc="run trigno_sim and connect to it"/>
  <arg name="host" default="127.0.0.1" doc="the TCU computer"/>
  <arg name="command_port" default="50040"/>
  <arg name="emg_port" default="50041"/>
  <arg name="acc_port" default="50042"/>
  <arg name="im_emg_port" default="50043"/>
  <arg name="im_aux_port" default="50044"/>
  <arg name="config" default="$(find delsys_trigno)/config/trigno.yaml" doc="trigno node preset"/>
  <arg name="sim_config" default="$(find delsys_trigno)/config/trigno_sim.yaml" doc="emulator preset"/>
  <arg name="signal" default="synthetic" doc="emulator signal: synthetic, counter or file"/>
  <arg name="signal_file" default="" doc="emulator signal file (.npz or .csv) for signal:=file"/>
  <arg name="_signal_file" value="$(eval arg('signal_file') if arg('signal_file')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('signal_file'))"/>
  <arg name="ports_param" default="" doc="take the ports from this parameter (trigno_sim's ~bound_ports)"/>
  <arg name="output" default="screen"/>

  <node if="$(arg sim)" pkg="delsys_trigno" type="trigno_sim" name="trigno_sim" output="$(arg output)" clear_params="true">
    <rosparam command="load" file="$(arg sim_config)"/>
    <param name="host" value="$(arg host)"/>
    <param name="command_port" value="$(arg command_port)"/>
    <param name="emg_port" value="$(arg emg_port)"/>
    <param name="acc_port" value="$(arg acc_port)"/>
    <param name="im_emg_port" value="$(arg im_emg_port)"/>
    <param name="im_aux_port" value="$(arg im_aux_port)"/>
    <param name="signal" value="$(arg signal)"/>
    <param name="signal_file" value="$(arg _signal_file)"/>
  </node>

  <node pkg="delsys_trigno" type="trigno" name="trigno" output="$(arg output)" required="true" clear_params="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="host" value="$(arg host)"/>
    <param name="command_port" value="$(arg command_port)"/>
    <param name="emg_port" value="$(arg emg_port)"/>
    <param name="acc_port" value="$(arg acc_port)"/>
    <param name="im_emg_port" value="$(arg im_emg_port)"/>
    <param name="im_aux_port" value="$(arg im_aux_port)"/>
    <param name="ports_param" value="$(arg ports_param)"/>
  </node>
</launch>
