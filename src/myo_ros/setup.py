from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

PACKAGES = ["myo_ros", "myo_ros.cli", "myo_ros.client", "myo_ros.emulator", "myo_ros.nodes"]
setup(**generate_distutils_setup(packages=PACKAGES, package_dir={"": "src"}))
