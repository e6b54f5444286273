<launch>
  <!-- Phase II: learn ACRL policies for the learned joints from a recorded demonstration.
       mode:=offline (default) trains on the bag in simulation, fast (the `train` tool):
         roslaunch acrl_lfd learn.launch bag:=$HOME/.ros/lfd/session.bag test_bag:=$HOME/.ros/lfd/held_out.bag
       mode:=online plays the bag's EMG and targets in real time while acrl_policy learns on the arm, driving
       the learned joints with velocity commands every 40 ms (reward from the arm's own angles; loop:=true
       replays it until stopped with Ctrl-C):
         roslaunch acrl_lfd learn.launch mode:=online bag:=$HOME/.ros/lfd/session.bag              (the arm)
         roslaunch acrl_lfd learn.launch mode:=online sim:=true bag:=$(rospack find acrl_lfd)/../../tests/bags/demo_train.bag
       The replayed EMG also drives the elbow through bento_trigno, as it did while recording (elbow:=false
       leaves the elbow to someone else). The policy is saved to save_to every save_period seconds and when
       the bag ends (the launch then stops). -->
  <arg name="mode" default="offline" doc="offline | online"/>
  <arg name="bag" doc="the demonstration bag (record_demonstration.launch, or synthesize_demonstration)"/>
  <arg name="_bag" value="$(eval arg('bag') if arg('bag')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('bag'))"/>
  <arg name="out" default="$(env HOME)/.ros/lfd/learn" doc="output directory (offline: train's files)"/>
  <arg name="_out" value="$(eval arg('out') if arg('out')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('out'))"/>
  <arg name="config" default="" doc="YAML merged over acrl_lfd's config/lfd.yaml"/>
  <arg name="_config" value="$(eval arg('config') if arg('config')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('config'))"/>
  <!-- offline -->
  <arg name="test_bag" default="" doc="offline: held-out bag to score on"/>
  <arg name="_test_bag" value="$(eval arg('test_bag') if arg('test_bag')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('test_bag'))"/>
  <arg name="preset" default="study1" doc="learning preset in config/learning.yaml"/>
  <arg name="minutes" default="45" doc="offline: simulated training time per run"/>
  <arg name="runs" default="10" doc="offline: independent runs"/>
  <arg name="workers" default="0" doc="offline: parallel processes (0: all cores)"/>
  <!-- online -->
  <arg name="sim" default="false" doc="online: the emulated arm (bento_arm.launch sim:=true)"/>
  <arg name="sim_link" default="$(env HOME)/.ros/ttyBENTO_SIM" doc="online, sim: the emulator's pseudo-terminal link"/>
  <arg name="arm_config" default="$(find bento_controller)/config/bento_arm.yaml" doc="online: the arm configuration"/>
  <arg name="elbow" default="true" doc="online: the replayed EMG drives the elbow (bento_trigno)"/>
  <arg name="policy" default="" doc="online: continue learning this policy file (empty: fresh learners of preset)"/>
  <arg name="_policy" value="$(eval arg('policy') if arg('policy')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('policy'))"/>
  <arg name="save_to" default="$(arg _out)/policy_online.npz" doc="online: where the policy is saved"/>
  <arg name="_save_to" value="$(eval arg('save_to') if arg('save_to')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('save_to'))"/>
  <arg name="save_period" default="60" doc="online: seconds between saves"/>
  <arg name="start" default="0" doc="online: start this many seconds into the bag"/>
  <arg name="duration" default="0" doc="online: play only this many seconds of the bag (0: all)"/>
  <arg name="loop" default="false" doc="online: play the bag (or its start..duration stretch) over and over"/>
  <arg name="seed" default="0" doc="online: seed of the learners' action noise"/>

  <!-- the optional command-line parts (an eval must be a whole attribute) -->
  <arg name="train_options" value="$(eval ('--test ' + _test_bag if _test_bag else '')
       + (' --workers ' + str(workers) if int(workers) else '') + (' --config ' + _config if _config else ''))"/>
  <arg name="play_options" value="$(eval '-s ' + str(start) + (' -u ' + str(duration) if float(duration) > 0 else '')
       + (' --loop' if loop else ''))"/>

  <group if="$(eval mode == 'offline')">
    <node pkg="acrl_lfd" type="train" name="train" output="screen" required="true"
          args="$(arg _bag) --out $(arg _out) --preset $(arg preset) --minutes $(arg minutes) --runs $(arg runs) $(arg train_options)"/>
  </group>

  <group if="$(eval mode == 'online')">
    <include file="$(find bento_controller)/launch/bento_arm.launch">
      <arg name="sim" value="$(arg sim)"/>
      <arg name="sim_link" value="$(arg sim_link)"/>
      <arg name="config" value="$(arg arm_config)"/>
    </include>
    <include if="$(arg elbow)" file="$(find bento_teleop)/launch/bento_trigno.launch"/>
    <node pkg="acrl_lfd" type="acrl_policy" name="acrl_policy" output="screen" clear_params="true">
      <param name="learning" value="true"/>
      <param name="policy" value="$(arg _policy)"/>
      <param name="preset" value="$(arg preset)"/>
      <param name="config" value="$(arg _config)"/>
      <param name="arm_config" value="$(arg arm_config)"/>
      <param name="save_to" value="$(arg _save_to)"/>
      <param name="save_period" value="$(arg save_period)"/>
      <param name="seed" value="$(arg seed)"/>
    </node>
    <!-- waits for the learner (the only subscriber of /lfd/targets) before it plays; its end ends the run -->
    <node pkg="rosbag" type="play" name="demonstration_player" required="true" output="screen"
          args="--quiet --wait-for-subscribers $(arg play_options) --topics /trigno/emg /lfd/targets --bags=$(arg _bag)"/>
  </group>
</launch>
