<?xml version="1.0"?>
<package format="3">
  <name>bento_common</name>
  <version>0.1.0</version>
  <description>The stack's shared base: configuration validation with clear errors, diagnostics built the same way by every driver, and waiting on positive evidence for tests.</description>
  <maintainer email="bento-lfd@users.noreply.github.com">Bento Arm LfD maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-jsonschema</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <test_depend>python3-pytest</test_depend>
</package>
