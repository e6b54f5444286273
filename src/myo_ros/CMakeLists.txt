cmake_minimum_required(VERSION 3.0.2)
project(myo_ros)

find_package(catkin REQUIRED COMPONENTS message_generation sensor_msgs std_msgs)

catkin_python_setup()

add_message_files(FILES EmgArray.msg MyoArm.msg)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS message_runtime sensor_msgs std_msgs)
