<launch>
  <!-- The cyberglove node reading a cyberglove_server. sim:=true also runs, on this machine, the emulated
       glove on a pseudo-terminal and a cyberglove_server reading it: glove_sim -> cyberglove_server -> cyberglove. -->
  <arg name="sim" default="false" doc="run glove_sim and cyberglove_server here and connect to them"/>
  <arg name="host" default="10.0.1.120" unless="$(arg sim)" doc="the cyberglove_server (the glove laptop)"/>
  <arg name="host" default="127.0.0.1" if="$(arg sim)"/>
  <arg name="port" default="5050" doc="the server's TCP port (sim: 0 picks a free one, with port_file)"/>
  <arg name="server_host" default="127.0.0.1" doc="sim: the address the local server listens on"/>
  <arg name="port_file" default="" doc="sim: the server writes its port here and the node reads it"/>
  <arg name="_port_file" value="$(eval arg('port_file') if arg('port_file')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('port_file'))"/>
  <arg name="duration" default="0" doc="experiment time [s]; 0 streams until shutdown"/>
  <arg name="rate" default="25" doc="sim: records per second the server sends"/>
  <arg name="glove_rate" default="100" doc="sim: the glove's sample rate [Hz]"/>
  <arg name="calibration" default="$(find cyberglove)/config/calibration/glove_sim.cal" doc="sim: calibration"/>
  <arg name="_calibration" value="$(eval arg('calibration') if arg('calibration')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('calibration'))"/>
  <arg name="source" default="synthetic" doc="sim: the emulated hand: synthetic, file or held"/>
  <arg name="file" default="" doc="sim: CSV of time and G_* angles for source:=file"/>
  <arg name="_file" value="$(eval arg('file') if arg('file')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('file'))"/>
  <arg name="link" default="$(env HOME)/.ros/ttyCYBERGLOVE_SIM" doc="sim: symlink to the emulated glove's pty"/>
  <arg name="config" default="$(find cyberglove)/config/cyberglove.yaml" doc="cyberglove node preset"/>
  <arg name="output" default="screen"/>

  <group if="$(arg sim)">
    <node pkg="cyberglove" type="glove_sim" name="glove_sim" output="$(arg output)">
      <rosparam command="load" file="$(find cyberglove)/config/glove_sim.yaml"/>
      <param name="source" value="$(arg source)"/>
      <param name="file" value="$(arg _file)"/>
      <param name="link" value="$(arg link)"/>
    </node>
    <node pkg="cyberglove" type="cyberglove_server" name="cyberglove_server" output="$(arg output)"
          args="--config $(find cyberglove)/config/cyberglove_server.json --glove $(arg link)
                --calibration $(arg _calibration) --host $(arg server_host) --port $(arg port) --rate $(arg rate)
                --glove-rate $(arg glove_rate) --port-file '$(arg _port_file)'"/>
  </group>

  <node pkg="cyberglove" type="cyberglove" name="cyberglove" output="$(arg output)" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="host" value="$(arg host)"/>
    <param name="port" value="$(arg port)"/>
    <param name="port_file" value="$(arg _port_file)"/>
    <param name="duration" value="$(arg duration)"/>
    <param name="expected_rate" value="$(arg rate)"/>
  </node>
</launch>
