<launch>
  <!-- Chapter 5's predictions: the gvf node (a Horde of GVFs on a fixed update period, /gvf/predictions)
       and vision_features (the camera's object signal, /vision/object).

       sim:=true plays a three-object session bag (default: the fixture) on its own clock: the Myo EMG,
       the arm's joint states and the demonstrated targets as recorded, and the camera through camera_sim,
       which renders a frame from each recorded scene state for vision_features to classify live. The
       bag's own /vision/object answers are moved to /recorded/vision/object.
       Without sim, the nodes read the live topics (remap the camera with image:=...). -->
  <arg name="sim" default="false"/>
  <arg name="bag" default="$(find acrl_lfd)/../../tests/bags/objects_train.bag" doc="session played with sim:=true"/>
  <arg name="_bag" value="$(eval arg('bag') if arg('bag')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('bag'))"/>
  <arg name="rate" default="1.0" doc="playback speed factor with sim:=true"/>
  <arg name="start" default="0.0" doc="start this many seconds into the bag"/>
  <arg name="image" default="/camera/image_raw" doc="the camera's sensor_msgs/Image topic"/>
  <arg name="vision" default="true" doc="run vision_features (false: /vision/object comes from elsewhere)"/>
  <arg name="vision_config" default="$(find acrl_lfd)/config/vision.yaml"/>
  <arg name="config" default="$(find acrl_lfd)/config/gvf.yaml" doc="the GVFs and their signals"/>
  <arg name="_config" value="$(eval arg('config') if arg('config')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('config'))"/>
  <arg name="without" default="" doc="also learn every GVF without this signal, e.g. object"/>
  <arg name="load_weights" default="" doc="start from these weights (npz + json base path)"/>
  <arg name="_load_weights" value="$(eval arg('load_weights') if arg('load_weights')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('load_weights'))"/>
  <arg name="save_weights" default="" doc="save the weights here at shutdown and on ~save_weights"/>
  <arg name="_save_weights" value="$(eval arg('save_weights') if arg('save_weights')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('save_weights'))"/>

  <param if="$(arg sim)" name="/use_sim_time" value="true"/>
  <node if="$(arg sim)" pkg="rosbag" type="play" name="session_player" required="true"
        args="--clock --hz=200 --quiet -r $(arg rate) -s $(arg start) $(arg _bag)">
    <remap from="/vision/object" to="/recorded/vision/object"/>
  </node>
  <include if="$(arg vision)" file="$(find acrl_lfd)/launch/vision.launch">
    <arg name="sim" value="$(arg sim)"/>
    <arg name="image" value="$(arg image)"/>
    <arg name="config" value="$(arg vision_config)"/>
  </include>
  <node pkg="acrl_lfd" type="gvf" name="gvf" output="screen">
    <param name="config" value="$(arg _config)"/>
    <param name="without" value="$(arg without)"/>
    <param name="load_weights" value="$(arg _load_weights)"/>
    <param name="save_weights" value="$(arg _save_weights)"/>
  </node>
</launch>
