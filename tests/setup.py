from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["bento_lfd_tests", "bento_lfd_tests.nodes"],
                                 package_dir={"": "src"}))
