from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

PACKAGES = ["delsys_trigno", "delsys_trigno.cli", "delsys_trigno.client", "delsys_trigno.emulator",
            "delsys_trigno.nodes"]
setup(**generate_distutils_setup(packages=PACKAGES, package_dir={"": "src"}))
