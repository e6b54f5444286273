"""A launch file run on a roscore of the benchmark's own, and CPU time from /proc.

A private master on a free port (bento_common's) keeps a benchmark's nodes apart from anything else on
the machine; its work directory (the launch file, the logs) is kept when a run fails, to say why.
"""

from __future__ import annotations

import os
import shutil
import tempfile

from bento_common.launcher import Child
from bento_common.testing.roscore import PrivateRoscore
from bento_common.waiting import WaitTimeoutError, wait_for


def emulated_trigno_nodes(sim_params: str = "") -> str:
    """Launch XML for trigno_sim on free ports and the trigno node that finds them (no <launch> tag).

    ``sim_params`` is extra XML inside the trigno_sim node, e.g. a signal or a sensor list.
    """
    ports = "".join(
        f'\n    <param name="{name}" value="0"/>'
        for name in ("command_port", "emg_port", "acc_port", "im_emg_port", "im_aux_port")
    )
    return f"""  <node pkg="delsys_trigno" type="trigno_sim" name="trigno_sim">
    <rosparam command="load" file="$(find delsys_trigno)/config/trigno_sim.yaml"/>{sim_params}{ports}
  </node>
  <node pkg="delsys_trigno" type="trigno" name="trigno">
    <rosparam command="load" file="$(find delsys_trigno)/config/trigno.yaml"/>
    <param name="ports_param" value="/trigno_sim/bound_ports"/>
  </node>
"""

def cpu_seconds(stat_path: str) -> float:
    """User + system CPU time of a /proc/<pid>/stat or /proc/self/task/<tid>/stat entry."""
    with open(stat_path) as stat:
        fields = stat.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def process_cpu_seconds(pid: int) -> float:
    return cpu_seconds(f"/proc/{pid}/stat")


def thread_cpu_seconds(native_id: int) -> float:
    return cpu_seconds(f"/proc/self/task/{native_id}/stat")


class PrivateLaunch:
    """roslaunch of one launch text on a roscore of its own; this process becomes that master's client."""

    def __init__(self, prefix: str) -> None:
        self.work = tempfile.mkdtemp(prefix=prefix)
        self.roscore = PrivateRoscore(self.work)
        self.roscore.attach()
        self.log_path = os.path.join(self.roscore.log_dir, "roslaunch.log")
        self._launch: Child | None = None

    def start(self, launch_text: str, name: str = "bench.launch") -> None:
        launch_file = os.path.join(self.work, name)
        with open(launch_file, "w") as out:
            out.write(launch_text)
        self.roscore.start()
        self._launch = self.roscore.launch("roslaunch", "", launch_file, {})

    def wait_for_master(self, timeout: float = 60.0) -> bool:
        try:
            wait_for(self.roscore.online, "the roscore", timeout, interval=0.2)
        except WaitTimeoutError:
            return False
        return True

    def close(self, keep: bool) -> None:
        """Stop the launch, then the roscore; remove the work directory unless ``keep``."""
        if self._launch is not None:
            self._launch.stop()
        self.roscore.stop()
        if not keep:
            shutil.rmtree(self.work, ignore_errors=True)
