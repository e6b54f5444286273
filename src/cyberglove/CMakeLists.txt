cmake_minimum_required(VERSION 3.0.2)
project(cyberglove)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs)

catkin_python_setup()

add_service_files(FILES InjectFault.srv)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs)

catkin_install_python(PROGRAMS nodes/${PROJECT_NAME} nodes/glove_sim scripts/${PROJECT_NAME}_server
  scripts/glove_emulator
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY config launch
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/${PROJECT_NAME}_launch.test)
  add_rostest(test/${PROJECT_NAME}_reconnect.test)
  add_rostest(test/${PROJECT_NAME}_serial.test)
endif()
