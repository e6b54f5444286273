<launch>
  <!-- The experiment's hardware, shared by every phase: the Bento Arm driver, the EMG driver (a Delsys
       Trigno or a Myo), bento_trigno (EMG -> elbow velocity) and the CyberGlove client. With sim:=true
       every device is its emulator (speaking the real wire protocol to the real driver) and the live
       virtual subject (acrl_lfd live_subject) closes the loop: it watches the elbow, makes the muscle
       activity that moves it, and moves its glove hand and training wrist.

         <include file="$(find acrl_lfd)/launch/include/hardware.launch">
           <arg name="sim" value="$(arg sim)"/> <arg name="emg" value="$(arg emg)"/> ...
         </include>

       Args
         sim            false | true: emulators + virtual subject instead of the devices
         emg            trigno | myo: the EMG source of the elbow (bento_trigno.yaml or bento_myo.yaml); the
                        Trigno runs with either, for its orientation sensor on the training wrist
         subject        with sim: run the live virtual subject (default: true when sim)
         trigno_host    the Trigno Control Utility's computer (real hardware; the emulator is on this machine)
         glove_host     the cyberglove_server's computer (the glove laptop; real hardware)
         glove_port     its TCP port (5050)
         myo_port       the BLED112's serial device (empty: auto-detect); myo_mac the armband (empty: first)
         arm_port       the arm's serial device (empty: bus.port of arm_config)
         arm_config     the arm configuration YAML
         emg_config     bento_trigno preset (empty: bento_trigno.yaml for trigno, bento_myo.yaml for myo)
         subject_config YAML merged over acrl_lfd's subject.yaml (empty: none); seed: the subject's seed
         free_ports     sim: bind free ports and private pty links, so several runs can share a machine
         sim_host       sim: the address the emulated Trigno Control Utility and glove server listen on,
                        and the drivers reach them at (127.0.0.1; the tests use a second loopback address)
         machine        run every node of this file on that machine (its address) through ROS's
                        <machine> tag and ssh; empty: this machine. Nodes after this file run here.
         machine_user   the ssh user there; env_loader: the script that sets the environment there
                        (acrl_lfd's env_loader.sh: the workspace at the same path, ~/.ros/bento_env.sh)
         output         screen | log
       Topics (the ROS graph contract): /bento/joint_states, /bento/joint_command, /trigno/emg, /trigno/imu
       (or /myo_emg), /cyberglove/calibrated/joint_states, /bento_trigno/processed, /diagnostics. -->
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
  <arg name="_subject_config" value="$(eval arg('subject_config') if arg('subject_config')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('subject_config'))"/>
  <arg name="seed" default="-1" doc="-1: the seed of subject.yaml"/>
  <arg name="free_ports" default="false"/>
  <arg name="sim_host" default="127.0.0.1"/>
  <arg name="machine" default=""/>
  <arg name="machine_user" default="$(optenv USER root)"/>
  <arg name="env_loader" default="$(find acrl_lfd)/env_loader.sh"/>
  <arg name="output" default="screen"/>

  <machine if="$(eval machine != '')" name="bento_hardware" address="$(arg machine)" user="$(arg machine_user)"
           env-loader="$(arg env_loader)" default="true" timeout="20"/>

  <!-- derived values -->
  <arg name="_myo" value="$(eval emg == 'myo')"/>
  <arg name="_bad_emg" value="$(eval emg not in ('trigno', 'myo'))"/>
  <arg name="_private" value="$(eval sim and free_ports)"/>
  <arg name="_tag" value="$(anon hardware)"/>
  <arg name="_sim_link" value="$(eval (env('HOME') + '/.ros/ttyBENTO_' + arg('_tag')) if arg('_private') else (env('HOME') + '/.ros/ttyBENTO_SIM'))"/>
  <arg name="_glove_link" value="$(eval (env('HOME') + '/.ros/ttyCYBERGLOVE_' + arg('_tag')) if arg('_private') else (env('HOME') + '/.ros/ttyCYBERGLOVE_SIM'))"/>
  <arg name="_glove_port_file" value="$(eval (env('HOME') + '/.ros/cyberglove_port_' + arg('_tag')) if arg('_private') else '')"/>
  <arg name="_emg_config" value="$(eval arg('emg_config') or (find('bento_teleop') + ('/config/bento_myo.yaml' if arg('emg') == 'myo' else '/config/bento_trigno.yaml')))"/>

  <!-- a wrong emg:= stops the launch here, naming itself -->
  <include if="$(arg _bad_emg)" file="hardware.launch: emg must be trigno or myo, not $(arg emg)"/>

  <include file="$(find bento_controller)/launch/bento_arm.launch">
    <arg name="sim" value="$(arg sim)"/>
    <arg name="config" value="$(arg arm_config)"/>
    <arg name="port" value="$(arg arm_port)"/>
    <arg name="sim_link" value="$(arg _sim_link)"/>
    <arg name="output" value="$(arg output)"/>
  </include>

  <!-- The Trigno always runs: its sensor on the training wrist gives the demonstrated wrist rotation;
       with emg:=trigno it also carries the biceps/triceps EMG. -->
  <include file="$(find delsys_trigno)/launch/trigno.launch">
    <arg name="sim" value="$(arg sim)"/>
    <arg name="host" value="$(eval arg('sim_host') if arg('sim') else arg('trigno_host'))"/>
    <arg name="command_port" value="$(eval 0 if arg('_private') else 50040)"/>
    <arg name="emg_port" value="$(eval 0 if arg('_private') else 50041)"/>
    <arg name="acc_port" value="$(eval 0 if arg('_private') else 50042)"/>
    <arg name="im_emg_port" value="$(eval 0 if arg('_private') else 50043)"/>
    <arg name="im_aux_port" value="$(eval 0 if arg('_private') else 50044)"/>
    <arg name="ports_param" value="$(eval '/trigno_sim/bound_ports' if arg('_private') else '')"/>
    <arg name="output" value="$(arg output)"/>
  </include>

  <include if="$(arg _myo)" file="$(find myo_ros)/launch/myo.launch">
    <arg name="sim" value="$(arg sim)"/>
    <arg name="port" value="$(arg myo_port)"/>
    <arg name="mac" value="$(arg myo_mac)"/>
    <arg name="emg_mode" value="raw"/>
    <arg name="output" value="$(arg output)"/>
  </include>

  <include file="$(find bento_teleop)/launch/bento_trigno.launch">
    <arg name="config" value="$(arg _emg_config)"/>
  </include>

  <include file="$(find cyberglove)/launch/cyberglove.launch">
    <arg name="sim" value="$(arg sim)"/>
    <arg name="host" value="$(eval arg('sim_host') if arg('sim') else arg('glove_host'))"/>
    <arg name="server_host" value="$(arg sim_host)"/>
    <arg name="port" value="$(eval 0 if arg('_private') else arg('glove_port'))"/>
    <arg name="port_file" value="$(arg _glove_port_file)"/>
    <arg name="link" value="$(arg _glove_link)"/>
    <arg name="source" value="$(eval 'held' if arg('subject') else 'synthetic')"/>
    <arg name="output" value="$(arg output)"/>
  </include>

  <node if="$(eval sim and subject)" pkg="acrl_lfd" type="live_subject" name="live_subject"
        output="$(arg output)" clear_params="true">
    <param name="emg" value="$(arg emg)"/>
    <param name="config" value="$(arg _subject_config)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="emg_config" value="$(arg _emg_config)"/>
  </node>

  <!-- what follows the include runs on this machine again -->
  <machine if="$(eval machine != '')" name="this_machine" address="localhost" default="true"/>
</launch>
