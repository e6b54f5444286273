<launch>
  <!-- A deployment trial in simulation, recorded for scoring: deploy.launch sim:=true (the emulated arm and
       Trigno, bento_trigno driving the elbow from the EMG, acrl_policy driving wrist and hand) with the live
       virtual subject as the user: it watches the emulated elbow and makes the muscle activity that moves
       it, as in the record phase. Its intended wrist and hand angles (/live_subject/intent) stand in for
       /lfd/targets, so acrl_policy's /acrl/<joint>/step carry the error; the policy is never given them
       to learn from (learning stays off). The recording begins with the policy's first step and the
       launch ends with it.

         roslaunch acrl_lfd deploy_trial.launch policy:=$HOME/.ros/lfd/learn/policy_run00.npz \
             bag:=/tmp/trial.bag duration:=60 seed:=2

       Args
         policy       the policy file (train's policy_runNN.npz)
         bag          NAME.bag: where the trial is recorded (one chunk: NAME_0.bag)
         duration     seconds recorded, from the policy's first step (the launch ends then)
         seed         the subject's seed (-1: subject.yaml's); another seed than the demonstration's gives
                      curls the policy has not seen
         subject_config  YAML merged over subject.yaml
         sim_link     the servo emulator's pseudo-terminal link
         free_ports   the emulated Trigno Control Utility on free ports (several runs on one machine)
         output       screen | log -->
  <arg name="policy"/>
  <arg name="bag"/>
  <arg name="_bag" value="$(eval arg('bag') if arg('bag')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('bag'))"/>
  <arg name="duration" default="60"/>
  <arg name="seed" default="-1"/>
  <arg name="subject_config" default=""/>
  <arg name="_subject_config" value="$(eval arg('subject_config') if arg('subject_config')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('subject_config'))"/>
  <arg name="sim_link" default="$(env HOME)/.ros/ttyBENTO_SIM"/>
  <arg name="free_ports" default="true"/>
  <arg name="output" default="screen"/>

  <group>
    <remap from="/lfd/targets" to="/live_subject/intent"/>
    <include file="$(find acrl_lfd)/launch/deploy.launch">
      <arg name="sim" value="true"/>
      <arg name="policy" value="$(arg policy)"/>
      <arg name="sim_link" value="$(arg sim_link)"/>
      <arg name="free_ports" value="$(arg free_ports)"/>
    </include>
  </group>

  <node pkg="acrl_lfd" type="live_subject" name="live_subject" output="$(arg output)" clear_params="true">
    <param name="emg" value="trigno"/>
    <param name="config" value="$(arg _subject_config)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="emg_config" value="$(find bento_teleop)/config/bento_trigno.yaml"/>
  </node>

  <node pkg="acrl_lfd" type="record_bag" name="record_trial" output="$(arg output)" required="true"
        args="$(arg _bag) --size 1024 --duration $(arg duration) --wait-for /acrl/hand/step
              /trigno/emg /bento/joint_states /live_subject/intent /acrl/wrist_rotation/step
              /acrl/wrist_flexion/step /acrl/hand/step /bento/joint_command /bento_trigno/processed
              /diagnostics"/>
</launch>
