cmake_minimum_required(VERSION 3.0.2)
project(acrl_lfd)

find_package(catkin REQUIRED COMPONENTS diagnostic_msgs message_generation sensor_msgs std_msgs)

catkin_python_setup()

add_message_files(FILES EmgFeatures.msg GvfPredictions.msg LearnerStep.msg SceneState.msg VisionObject.msg)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS diagnostic_msgs message_runtime sensor_msgs std_msgs)

catkin_install_python(PROGRAMS scripts/train scripts/evaluate scripts/sweep scripts/sim_experiment
  scripts/offline_experiment scripts/check_demonstration scripts/record_bag scripts/synthesize_demonstration
  scripts/synthesize_objects scripts/predict scripts/calibrate_vision scripts/goal_check scripts/preset_table
  scripts/plot_preset_curves scripts/error_floor
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
catkin_install_python(PROGRAMS nodes/acrl_policy nodes/camera_sim nodes/demonstration_mapping nodes/gvf
  nodes/live_subject nodes/vision_features
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES env_loader.sh DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}
  PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/vision_features.test)
  add_rostest(test/gvf_launch.test)
  add_rostest(test/record_demonstration.test)
  add_rostest(test/learn_online.test)
  add_rostest(test/deploy_launch.test)
endif()
