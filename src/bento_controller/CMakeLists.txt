cmake_minimum_required(VERSION 3.0.2)
project(bento_controller)

find_package(catkin REQUIRED COMPONENTS diagnostic_msgs dynamic_reconfigure message_generation sensor_msgs std_msgs std_srvs)

catkin_python_setup()

add_message_files(FILES JointCommand.msg MotorState.msg MotorStateArray.msg)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS diagnostic_msgs dynamic_reconfigure message_runtime sensor_msgs std_msgs std_srvs)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
endif()
