from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(
    **generate_distutils_setup(
        packages=[
            "acrl_lfd", "acrl_lfd.learning", "acrl_lfd.agent", "acrl_lfd.demonstrations",
            "acrl_lfd.training", "acrl_lfd.runtime", "acrl_lfd.scoring", "acrl_lfd.experiments",
            "acrl_lfd.study", "acrl_lfd.prediction", "acrl_lfd.vision", "acrl_lfd.subject",
            "acrl_lfd.emulator", "acrl_lfd.nodes", "acrl_lfd.cli",
        ],
        package_dir={"": "src"},
    )
)
