cmake_minimum_required(VERSION 3.0.2)
project(myo_ros)

find_package(catkin REQUIRED COMPONENTS message_generation sensor_msgs std_msgs)

catkin_python_setup()

add_message_files(FILES Activation.msg EmgArray.msg MyoArm.msg)
add_service_files(FILES InjectFault.srv)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS message_runtime sensor_msgs std_msgs)

catkin_install_python(PROGRAMS nodes/myo_raw nodes/myo_sim scripts/myo_emulator
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY config launch
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/myo_raw.test ARGS emg_mode:=raw)
  add_rostest(test/myo_raw.test ARGS emg_mode:=filtered)
  add_rostest(test/myo_raw.test ARGS emg_mode:=preprocessed)
  add_rostest(test/myo_faults.test)
  add_rostest(test/myo_launch.test)
  add_rostest(test/multiple_myo.test)
endif()
