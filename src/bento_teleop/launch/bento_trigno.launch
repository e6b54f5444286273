<launch>
  <!-- EMG -> proportional joint velocity: /trigno/emg in, /bento/joint_command (VELOCITY) out.
       roslaunch bento_teleop bento_trigno.launch                 (a trigno driver runs elsewhere)
       roslaunch bento_teleop bento_trigno.launch sim:=true       (also the Trigno emulator + driver)
       roslaunch bento_teleop bento_trigno.launch config:=$HOME/tuned.yaml -->
  <arg name="config" default="$(find bento_teleop)/config/bento_trigno.yaml"
       doc="mapping preset YAML: channels (gain/threshold/max), groups, rate, stale_timeout"/>
  <arg name="_config" value="$(eval arg('config') if arg('config')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('config'))"/>
  <arg name="save_file" default="" doc="where ~save_config writes the tuned mapping (empty: the config file)"/>
  <arg name="_save_file" value="$(eval arg('save_file') if arg('save_file')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('save_file'))"/>
  <arg name="sim" default="false" doc="also start the Trigno base-station emulator and the trigno driver"/>

  <include if="$(arg sim)" file="$(find delsys_trigno)/launch/trigno.launch">
    <arg name="sim" value="true"/>
  </include>

  <!-- clear_params: gains and thresholds an earlier run left on the parameter server (and its
       dynamic_reconfigure values) must not outlive it: the preset file is the truth at start-up. -->
  <node pkg="bento_teleop" type="bento_trigno" name="bento_trigno" output="screen" required="false"
        clear_params="true">
    <param name="config_file" value="$(arg _config)"/>
    <param name="save_file" value="$(arg _save_file)"/>
  </node>
</launch>
