from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(
    packages=["cyberglove", "cyberglove.cli", "cyberglove.glove", "cyberglove.bridge", "cyberglove.emulator",
              "cyberglove.nodes"],
    package_dir={"": "src"},
))
