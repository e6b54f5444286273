cmake_minimum_required(VERSION 3.0.2)
project(bento_teleop)

find_package(catkin REQUIRED COMPONENTS dynamic_reconfigure)

catkin_python_setup()

# The mappings' online tuning (rqt_reconfigure); must come before catkin_package().
generate_dynamic_reconfigure_options(cfg/BentoTrigno.cfg cfg/BentoCyberglove.cfg)

catkin_package(CATKIN_DEPENDS dynamic_reconfigure)

catkin_install_python(PROGRAMS nodes/bento_cyberglove nodes/bento_trigno scripts/check_config
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY config launch
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/bento_trigno.test)
  add_rostest(test/bento_cyberglove.test)
endif()
