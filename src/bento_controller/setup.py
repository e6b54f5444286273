from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(
    packages=["bento_controller", "bento_controller.cli", "bento_controller.driver",
              "bento_controller.emulator", "bento_controller.nodes"],
    package_dir={"": "src"}))
