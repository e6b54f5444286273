"""Launch files as roslaunch reads them, and a roscore of the test's own with commands run against it."""

from __future__ import annotations

import pytest

from bento_common.testing.launch_files import load_launch, package_of
from bento_common.testing.roscore import private_roscore

pytestmark = pytest.mark.ros

LAUNCH = """<launch>
  <arg name="sim" default="false"/>
  <arg name="rate" default="50"/>
  <node pkg="delsys_trigno" type="trigno" name="trigno">
    <param name="rate" value="$(arg rate)"/>
  </node>
  <group ns="left" if="$(arg sim)">
    <node pkg="delsys_trigno" type="trigno_sim" name="trigno_sim"/>
  </group>
</launch>
"""


def test_a_launch_file_resolves_with_its_arguments(tmp_path):
    path = tmp_path / "two.launch"
    path.write_text(LAUNCH)
    launch = load_launch(str(path))
    assert launch.names == ["/trigno"] and launch.params["/trigno/rate"] == 50
    launch = load_launch(str(path), "sim:=true", "rate:=100")
    assert launch.names == ["/left/trigno_sim", "/trigno"] and launch.params["/trigno/rate"] == 100
    assert launch.nodes["/left/trigno_sim"].package == "delsys_trigno"


def test_the_package_of_a_file_is_named_by_its_package_xml(tmp_path):
    assert package_of(__file__) == "bento_common"
    assert package_of(str(tmp_path / "two.launch")) is None


def test_a_private_roscore_runs_commands_against_itself(tmp_path):
    with private_roscore(str(tmp_path)) as ros:
        assert ros.run(["rosparam", "set", "/answer", "42"]).returncode == 0
        assert ros.has_param("/answer") and not ros.has_param("/question")
        assert ros.env["ROS_HOME"] == str(tmp_path)
        assert ros.online()
    assert not ros.online()
