cmake_minimum_required(VERSION 3.0.2)
project(bento_lfd_tests)

find_package(catkin REQUIRED)

catkin_python_setup()

catkin_package()

catkin_install_python(PROGRAMS nodes/message_relay
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # Every launch file in test/ is a rostest of the whole stack.
  file(GLOB _stack_rostests RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS test/*.test)
  foreach(_rostest ${_stack_rostests})
    add_rostest(${_rostest})
  endforeach()
endif()
