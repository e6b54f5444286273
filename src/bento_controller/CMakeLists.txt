cmake_minimum_required(VERSION 3.0.2)
project(bento_controller)

find_package(catkin REQUIRED COMPONENTS diagnostic_msgs message_generation sensor_msgs std_msgs std_srvs)

catkin_python_setup()

add_message_files(FILES EmgProcessed.msg JointCommand.msg MotorState.msg MotorStateArray.msg)
add_service_files(FILES InjectFault.srv)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS diagnostic_msgs message_runtime sensor_msgs std_msgs std_srvs)

catkin_install_python(PROGRAMS nodes/${PROJECT_NAME} nodes/dynamixel_sim
  scripts/check_config scripts/dynamixel_sim_cli
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY config launch
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/bento_arm_sim.test)
  add_rostest(test/${PROJECT_NAME}.test)
  add_rostest(test/dynamixel_sim.test)
endif()
