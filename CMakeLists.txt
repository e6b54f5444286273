# The repository root is the catkin workspace (`catkin_make --source .`). This is catkin's own top-level
# file, found in whichever ROS 1 installation is active (Noetic in /opt/ros, or Debian's in /usr).
cmake_minimum_required(VERSION 3.0.2)

string(REPLACE ":" ";" _ros_prefixes "$ENV{CMAKE_PREFIX_PATH}")
list(APPEND _ros_prefixes /opt/ros/noetic /usr)
set(CATKIN_TOPLEVEL_CMAKE "")
foreach(_prefix ${_ros_prefixes})
  if(NOT CATKIN_TOPLEVEL_CMAKE AND EXISTS "${_prefix}/share/catkin/cmake/toplevel.cmake")
    set(CATKIN_TOPLEVEL_CMAKE "${_prefix}/share/catkin/cmake/toplevel.cmake")
  endif()
endforeach()
if(NOT CATKIN_TOPLEVEL_CMAKE)
  message(FATAL_ERROR "catkin's toplevel.cmake was not found; run `make setup` to install ROS 1.")
endif()
include("${CATKIN_TOPLEVEL_CMAKE}")
