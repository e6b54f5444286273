cmake_minimum_required(VERSION 3.0.2)
project(bento_common)

find_package(catkin REQUIRED)

catkin_python_setup()

catkin_package()

catkin_install_python(PROGRAMS scripts/bento_launch
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
