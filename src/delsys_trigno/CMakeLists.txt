cmake_minimum_required(VERSION 3.0.2)
project(delsys_trigno)

find_package(catkin REQUIRED COMPONENTS diagnostic_msgs message_generation std_msgs)

catkin_python_setup()

add_message_files(FILES AuxBatch.msg EmgBatch.msg)
add_service_files(FILES Query.srv)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS diagnostic_msgs message_runtime std_msgs)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
endif()
