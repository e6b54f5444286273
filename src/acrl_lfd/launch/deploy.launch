<launch>
  <!-- Phase III: EMG drives the elbow (bento_trigno), stored ACRL policies drive the learned joints
       (wrist rotation, wrist flexion, hand) through acrl_policy, by their mean action unless learning:=true.
         roslaunch acrl_lfd deploy.launch policy:=$HOME/.ros/lfd/learn/policy_run00.npz host:=192.168.1.20
         roslaunch acrl_lfd deploy.launch policy:=... learning:=true save_to:=$HOME/.ros/lfd/deployed.npz
         roslaunch acrl_lfd deploy.launch policy:=... sim:=true            (emulated Trigno and arm)
         roslaunch acrl_lfd deploy.launch policy:=... sim:=true bag:=$(rospack find acrl_lfd)/../../tests/bags/demo_test.bag
       With bag:= a recorded session's EMG (and targets, for the diagnostics and learning) is played instead
       of the Trigno's. Safety: velocity bound and joint limits on every command; zero velocity when the EMG
       or the joint states go stale (stale_timeout) or on rosservice call /acrl_policy/enable false; a policy
       file that does not match the configuration stops acrl_policy before it sends anything. -->
  <arg name="policy" doc="the policy file (train's policy_runNN.npz, or learn.launch mode:=online's)"/>
  <arg name="_policy" value="$(eval arg('policy') if arg('policy')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('policy'))"/>
  <arg name="learning" default="false" doc="keep learning (ACRL on): needs /lfd/targets"/>
  <arg name="action" default="mean" doc="mean | sample: the action a frozen policy takes"/>
  <arg name="save_to" default="" doc="with learning: where the policy is saved (periodically, at shutdown)"/>
  <arg name="_save_to" value="$(eval arg('save_to') if arg('save_to')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('save_to'))"/>
  <arg name="config" default="" doc="YAML merged over acrl_lfd's config/lfd.yaml"/>
  <arg name="_config" value="$(eval arg('config') if arg('config')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('config'))"/>
  <arg name="enabled" default="true" doc="start enabled (false: zero velocity until ~enable true)"/>
  <arg name="stale_timeout" default="" doc="an input silent this long [s] stops the learned joints (default: acrl_policy's, 0.3)"/>
  <arg name="limit_margin" default="0.02" doc="no velocity toward a joint limit closer than this [rad]"/>
  <arg name="sim" default="false" doc="emulated Trigno base station and servo bus"/>
  <arg name="sim_link" default="$(env HOME)/.ros/ttyBENTO_SIM" doc="sim: the servo emulator's pseudo-terminal link"/>
  <arg name="free_ports" default="false" doc="sim: the emulated Trigno Control Utility on free ports (several runs on one machine)"/>
  <arg name="_free" value="$(eval sim and free_ports)"/>
  <arg name="arm_config" default="$(find bento_controller)/config/bento_arm.yaml" doc="the arm configuration"/>
  <arg name="host" default="127.0.0.1" doc="Trigno Control Utility host (without sim and bag)"/>
  <arg name="emg_config" default="$(find bento_teleop)/config/bento_trigno.yaml" doc="the elbow's EMG mapping"/>
  <arg name="bag" default="" doc="play this session's EMG and targets instead of the Trigno's"/>
  <arg name="_bag" value="$(eval arg('bag') if arg('bag')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('bag'))"/>
  <arg name="start" default="0" doc="with bag: start this many seconds into it"/>
  <arg name="duration" default="0" doc="with bag: play only this many seconds (0: all)"/>

  <arg name="play_options" value="$(eval '-s ' + str(start) + (' -u ' + str(duration) if float(duration) > 0 else ''))"/>

  <include file="$(find bento_controller)/launch/bento_arm.launch">
    <arg name="sim" value="$(arg sim)"/>
    <arg name="sim_link" value="$(arg sim_link)"/>
    <arg name="config" value="$(arg arm_config)"/>
  </include>
  <include file="$(find bento_teleop)/launch/bento_trigno.launch">
    <arg name="config" value="$(arg emg_config)"/>
  </include>
  <include unless="$(eval bool(bag))" file="$(find delsys_trigno)/launch/trigno.launch">
    <arg name="sim" value="$(arg sim)"/>
    <arg name="host" value="$(arg host)"/>
    <arg name="command_port" value="$(eval 0 if arg('_free') else 50040)"/>
    <arg name="emg_port" value="$(eval 0 if arg('_free') else 50041)"/>
    <arg name="acc_port" value="$(eval 0 if arg('_free') else 50042)"/>
    <arg name="im_emg_port" value="$(eval 0 if arg('_free') else 50043)"/>
    <arg name="im_aux_port" value="$(eval 0 if arg('_free') else 50044)"/>
    <arg name="ports_param" value="$(eval '/trigno_sim/bound_ports' if arg('_free') else '')"/>
  </include>
  <!-- waits for acrl_policy (the only subscriber of /lfd/targets) before it plays -->
  <node if="$(eval bool(bag))" pkg="rosbag" type="play" name="session_player" output="screen"
        args="--quiet --wait-for-subscribers $(arg play_options) --topics /trigno/emg /lfd/targets --bags=$(arg _bag)"/>

  <node pkg="acrl_lfd" type="acrl_policy" name="acrl_policy" output="screen" clear_params="true">
    <param name="policy" value="$(arg _policy)"/>
    <param name="learning" value="$(arg learning)"/>
    <param name="action" value="$(arg action)"/>
    <param name="save_to" value="$(arg _save_to)"/>
    <param name="config" value="$(arg _config)"/>
    <param name="arm_config" value="$(arg arm_config)"/>
    <param name="enabled" value="$(arg enabled)"/>
    <param if="$(eval bool(arg('stale_timeout')))" name="stale_timeout" type="double" value="$(arg stale_timeout)"/>
    <param name="limit_margin" value="$(arg limit_margin)"/>
  </node>
</launch>
