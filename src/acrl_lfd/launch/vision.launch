<launch>
  <!-- The camera's object context: vision_features on a camera's image topic, publishing /vision/object
       and /vision/debug_image. sim:=true adds camera_sim, which renders the task scene from the scene
       states on /camera_sim/scene (a fixture bag's, or the session player's) onto the same topic. -->
  <arg name="sim" default="false"/>
  <arg name="image" default="/camera/image_raw" doc="sensor_msgs/Image topic of the camera"/>
  <arg name="config" default="$(find acrl_lfd)/config/vision.yaml" doc="objects and their HSV ranges"/>
  <arg name="_config" value="$(eval arg('config') if arg('config')[:1] in ('', '/', '~') else optenv('PWD', '.') + '/' + arg('config'))"/>
  <arg name="downscale" default="2" doc="shrink frames this many times before counting"/>
  <arg name="skip" default="0" doc="frames dropped between two processed ones"/>
  <arg name="encoding" default="rgb8" doc="camera_sim's encoding: rgb8, bgr8 or mono8"/>
  <arg name="width" default="640"/>
  <arg name="height" default="480"/>

  <node if="$(arg sim)" pkg="acrl_lfd" type="camera_sim" name="camera_sim" output="screen">
    <remap from="image" to="$(arg image)"/>
    <remap from="scene" to="/camera_sim/scene"/>
    <param name="encoding" value="$(arg encoding)"/>
    <param name="width" value="$(arg width)"/>
    <param name="height" value="$(arg height)"/>
  </node>
  <node pkg="acrl_lfd" type="vision_features" name="vision_features" output="screen">
    <remap from="image" to="$(arg image)"/>
    <param name="config" value="$(arg _config)"/>
    <param name="downscale" value="$(arg downscale)"/>
    <param name="skip" value="$(arg skip)"/>
  </node>
</launch>
