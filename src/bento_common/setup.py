from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["bento_common", "bento_common.cli", "bento_common.nodes",
                                           "bento_common.ports", "bento_common.testing"],
                                 package_dir={"": "src"}))
