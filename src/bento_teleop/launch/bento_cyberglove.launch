<launch>
  <!-- Glove -> Bento joint positions: /cyberglove/calibrated/joint_states in, /bento/joint_command (POSITION) out.
       roslaunch bento_teleop bento_cyberglove.launch                (the glove node and the arm run elsewhere)
       roslaunch bento_teleop bento_cyberglove.launch sim:=true      (also the emulated glove path and arm:
                                                                          glove_sim -> cyberglove_server -> cyberglove,
                                                                          dynamixel_sim -> bento_controller) -->
  <arg name="config" default="$(find bento_teleop)/config/bento_cyberglove.yaml"
       doc="mapping preset YAML: channels (glove joints, scale, offset, limits, max_rate), rate, stale_timeout"/>
  <arg name="_config" value="$(eval arg('config') if arg('config')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('config'))"/>
  <arg name="arm_config" default="$(find bento_controller)/config/bento_arm.yaml" doc="arm configuration (joint limits)"/>
  <arg name="_arm_config" value="$(eval arg('arm_config') if arg('arm_config')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('arm_config'))"/>
  <arg name="sim" default="false" doc="also start the emulated glove path and the emulated arm"/>
  <arg name="glove_port" default="5050" doc="sim: the glove server's port (0 with glove_port_file: a free one)"/>
  <arg name="glove_port_file" default="" doc="sim: where the glove server writes its port"/>
  <arg name="glove_link" default="$(env HOME)/.ros/ttyCYBERGLOVE_SIM" doc="sim: the emulated glove's pty link"/>
  <arg name="glove_source" default="synthetic" doc="sim: the emulated hand: synthetic, file or held"/>
  <arg name="sim_link" default="$(env HOME)/.ros/ttyBENTO_SIM" doc="sim: the emulated servo bus's pty link"/>

  <group if="$(arg sim)">
    <include file="$(find cyberglove)/launch/cyberglove.launch">
      <arg name="sim" value="true"/>
      <arg name="port" value="$(arg glove_port)"/>
      <arg name="port_file" value="$(arg glove_port_file)"/>
      <arg name="link" value="$(arg glove_link)"/>
      <arg name="source" value="$(arg glove_source)"/>
    </include>
    <include file="$(find bento_controller)/launch/bento_arm.launch">
      <arg name="sim" value="true"/>
      <arg name="config" value="$(arg _arm_config)"/>
      <arg name="sim_link" value="$(arg sim_link)"/>
    </include>
  </group>

  <node pkg="bento_teleop" type="bento_cyberglove" name="bento_cyberglove" output="screen" clear_params="true">
    <param name="config_file" value="$(arg _config)"/>
    <param name="arm_config" value="$(arg _arm_config)"/>
  </node>
</launch>
