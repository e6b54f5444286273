<launch>
  <!-- Phase I, the demonstration (teleoperation, no learning): EMG drives the elbow (bento_trigno), the
       glove and the training wrist's IMU drive wrist and hand by position control (bento_cyberglove and
       demonstration_mapping, which also publishes /lfd/targets), and rosbag records the named topics.

         roslaunch acrl_lfd record_demonstration.launch sim:=true                     (all emulated)
         roslaunch acrl_lfd record_demonstration.launch trigno_host:=192.168.1.20 glove_host:=10.0.1.120
         roslaunch acrl_lfd record_demonstration.launch emg:=myo bag:=$HOME/data/s01_train
         check_demonstration ~/.ros/lfd/demonstration_<date>_0.bag ...             (right after)

       Args: those of include/hardware.launch (sim, emg, trigno_host, glove_host, glove_port, myo_port,
       myo_mac, arm_port, arm_config, emg_config, subject_config, seed, free_ports, sim_host, machine,
       machine_user, env_loader, output), and
         bag            NAME.bag: the bag (chunks NAME_0.bag, NAME_1.bag, ...); any other value is a prefix to
                        which rosbag appends the date (default ~/.ros/lfd/demonstration -> its chunks
                        ~/.ros/lfd/demonstration_<date>_0.bag, ...); the directory is made
         split_size     MB per chunk: a crash loses at most the chunk being written
         duration       stop recording after this long (30, 2m, 1h; empty: until Ctrl-C); the launch ends then
         lfd_config     YAML merged over lfd.yaml (the topics and the demonstration mapping)
         start_on       begin recording at the first message on this topic (sim: once the subject is
                        live; empty: at once) -->
  <arg name="sim" default="false"/>
  <arg name="emg" default="trigno"/>
  <arg name="subject" default="$(arg sim)"/>
  <arg name="trigno_host" default="127.0.0.1"/>
  <arg name="glove_host" default="10.0.1.120"/>
  <arg name="glove_port" default="5050"/>
  <arg name="myo_port" default=""/>
  <arg name="myo_mac" default=""/>
  <arg name="arm_port" default=""/>
  <arg name="arm_config" default="$(find bento_controller)/config/bento_arm.yaml"/>
  <arg name="emg_config" default=""/>
  <arg name="subject_config" default=""/>
  <arg name="seed" default="-1"/>
  <arg name="free_ports" default="false"/>
  <arg name="sim_host" default="127.0.0.1"/>
  <arg name="machine" default=""/>
  <arg name="machine_user" default="$(optenv USER root)"/>
  <arg name="env_loader" default="$(find acrl_lfd)/env_loader.sh"/>
  <arg name="output" default="screen"/>
  <arg name="bag" default="~/.ros/lfd/demonstration"/>
  <arg name="_bag" value="$(eval arg('bag') if arg('bag')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('bag'))"/>
  <arg name="split_size" default="64"/>
  <arg name="duration" default=""/>
  <arg name="lfd_config" default=""/>
  <arg name="_lfd_config" value="$(eval arg('lfd_config') if arg('lfd_config')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('lfd_config'))"/>
  <arg name="stop_with_recording" default="true" doc="the launch ends when the recording does (duration)"/>
  <arg name="start_on" default="$(eval '/live_subject/intent' if arg('sim') and arg('subject') else '')"/>

  <include file="$(find acrl_lfd)/launch/include/hardware.launch" pass_all_args="true"/>

  <include file="$(find bento_teleop)/launch/bento_cyberglove.launch">
    <arg name="arm_config" value="$(arg arm_config)"/>
  </include>

  <node pkg="acrl_lfd" type="demonstration_mapping" name="demonstration_mapping" output="$(arg output)"
        required="true" clear_params="true">
    <rosparam command="load" file="$(find acrl_lfd)/config/demonstration_mapping.yaml"/>
    <param name="arm_config" value="$(arg arm_config)"/>
    <param name="config" value="$(arg _lfd_config)"/>
  </node>

  <!-- The record phase's topics (lfd.yaml's topics, and what explains them). split: each chunk is a
       closed, indexed bag once the next begins; check_demonstration and train read the chunks together. -->
  <node pkg="acrl_lfd" type="record_bag" name="record_demonstration" output="$(arg output)"
        required="$(arg stop_with_recording)"
        args="$(arg _bag) --size $(arg split_size) --duration '$(arg duration)' --wait-for '$(arg start_on)'
              /trigno/emg /trigno/imu /cyberglove/calibrated/joint_states /bento/joint_states /lfd/targets
              /bento/joint_command /bento_trigno/processed /myo_emg /diagnostics /live_subject/intent"/>
</launch>
