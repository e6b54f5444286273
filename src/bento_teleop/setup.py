from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(
    packages=["bento_teleop", "bento_teleop.cli", "bento_teleop.mapping", "bento_teleop.nodes"],
    package_dir={"": "src"}))
