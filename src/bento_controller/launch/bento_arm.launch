<launch>
  <!-- The Bento Arm driver. With sim:=true the servo-bus emulator stands in for the arm:
         roslaunch bento_controller bento_arm.launch sim:=true
       On the arm (U2D2 named /dev/bento_arm by config/udev/99-bento-arm.rules):
         roslaunch bento_controller bento_arm.launch
         roslaunch bento_controller bento_arm.launch port:=/dev/ttyUSB0 config:=$(rospack find bento_controller)/config/wrist_hand_3dof.yaml -->
  <arg name="config" default="$(find bento_controller)/config/bento_arm.yaml" doc="arm configuration: bus settings and joints"/>
  <arg name="port" default="" doc="serial device; empty: bus.port of the configuration"/>
  <arg name="sim" default="false" doc="run against the emulated servo bus instead of the arm"/>
  <arg name="sim_link" default="$(env HOME)/.ros/ttyBENTO_SIM" doc="path the emulator links its pseudo-terminal to (sim:=true)"/>
  <arg name="connect_timeout" default="10.0" doc="how long the driver waits for the port to appear [s]"/>
  <arg name="shutdown" default="" doc="hold | torque_off at exit; empty: bus.shutdown of the configuration"/>
  <arg name="loop_rate" default="" doc="bus cycles/s; empty: bus.loop_rate of the configuration (sim:=true: sim_loop_rate)"/>
  <!-- The emulated bus answers on this computer's CPU: at the arm's 200 cycles/s the emulator and the
       driver wake each other over a thousand times a second (a request, a reply per servo), which on a
       small machine starves the rest of a simulated rig (EMG emulator, learners, rosbag). 100 still
       publishes the states at 50 Hz (docs/bento_controller.md). -->
  <arg name="sim_loop_rate" default="100" doc="sim:=true: bus cycles/s against the emulator, unless loop_rate is set"/>
  <arg name="output" default="screen"/>
  <!-- A relative config:= is the user's, from the folder roslaunch was started in (the nodes run in ~/.ros). -->
  <arg name="_config" value="$(eval arg('config') if arg('config')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('config'))"/>

  <!-- clear_params: what an earlier launch on the same roscore left in a node's namespace (a key
       since removed from the YAML, a typo since fixed) must not stay in force. Both nodes read the
       YAML itself, whole, so ~reload_config after editing the file replaces the configuration. -->
  <node if="$(arg sim)" pkg="bento_controller" type="dynamixel_sim" name="dynamixel_sim" output="$(arg output)"
        clear_params="true">
    <param name="config" value="$(arg _config)"/>
    <param name="link" value="$(arg sim_link)"/>
  </node>

  <node pkg="bento_controller" type="bento_controller" name="bento_controller" output="$(arg output)" required="true"
        clear_params="true">
    <param name="config_file" value="$(arg _config)"/>
    <param if="$(arg sim)" name="port" value="$(arg sim_link)"/>
    <param unless="$(arg sim)" name="port" value="$(arg port)"/>
    <param name="connect_timeout" value="$(arg connect_timeout)"/>
    <param name="shutdown" value="$(arg shutdown)"/>
    <param if="$(arg sim)" name="loop_rate" value="$(eval arg('loop_rate') or arg('sim_loop_rate'))"/>
    <param unless="$(arg sim)" name="loop_rate" value="$(arg loop_rate)"/>
  </node>
</launch>
