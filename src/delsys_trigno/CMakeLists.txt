cmake_minimum_required(VERSION 3.0.2)
project(delsys_trigno)

find_package(catkin REQUIRED COMPONENTS diagnostic_msgs message_generation std_msgs)

catkin_python_setup()

add_message_files(FILES Activation.msg AuxBatch.msg EmgBatch.msg Roll.msg)
add_service_files(FILES InjectFault.srv Query.srv SetActivation.srv SetRoll.srv)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS diagnostic_msgs message_runtime std_msgs)

catkin_install_python(PROGRAMS nodes/trigno nodes/trigno_sim scripts/trigno_emulator
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY config launch
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/trigno.test)
  add_rostest(test/trigno_faults.test)
  add_rostest(test/trigno_launch.test)
endif()
