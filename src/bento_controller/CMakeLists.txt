cmake_minimum_required(VERSION 3.0.2)
project(bento_controller)

find_package(catkin REQUIRED COMPONENTS diagnostic_msgs dynamic_reconfigure message_generation sensor_msgs std_msgs std_srvs)

catkin_python_setup()

add_message_files(FILES EmgProcessed.msg JointCommand.msg MotorState.msg MotorStateArray.msg)
add_service_files(FILES InjectFault.srv)
generate_messages(DEPENDENCIES std_msgs)

# bento_trigno's online tuning (rqt_reconfigure); must come before catkin_package().
generate_dynamic_reconfigure_options(cfg/BentoTrigno.cfg cfg/BentoCyberglove.cfg)

catkin_package(CATKIN_DEPENDS diagnostic_msgs dynamic_reconfigure message_runtime sensor_msgs std_msgs std_srvs)

catkin_install_python(PROGRAMS nodes/${PROJECT_NAME} nodes/bento_cyberglove nodes/bento_trigno nodes/dynamixel_sim
  scripts/check_config scripts/dynamixel_sim_cli
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY config launch
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/bento_arm_sim.test)
  add_rostest(test/${PROJECT_NAME}.test)
  add_rostest(test/bento_trigno.test)
  add_rostest(test/bento_cyberglove.test)
  add_rostest(test/dynamixel_sim.test)
endif()
