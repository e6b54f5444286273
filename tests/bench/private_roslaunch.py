"""A launch file run on a roscore of the benchmark's own, and CPU time from /proc.

A private master on a free port keeps a benchmark's nodes apart from anything else on the machine;
its work directory (the launch file, the roslaunch log) is kept when a run fails, to say why.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time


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

def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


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
    """roslaunch of one launch text on its own master; this process becomes that master's client."""

    def __init__(self, prefix: str) -> None:
        self.port = free_port()
        os.environ["ROS_MASTER_URI"] = f"http://127.0.0.1:{self.port}"
        os.environ.setdefault("ROS_HOSTNAME", "127.0.0.1")
        self.work = tempfile.mkdtemp(prefix=prefix)
        self.log_path = os.path.join(self.work, "roslaunch.log")
        self._process: subprocess.Popen | None = None
        self._log = None

    def start(self, launch_text: str, name: str = "bench.launch") -> None:
        launch_file = os.path.join(self.work, name)
        with open(launch_file, "w") as out:
            out.write(launch_text)
        self._log = open(self.log_path, "w")  # noqa: SIM115 (kept open for the child)
        self._process = subprocess.Popen(
            ["roslaunch", "--port", str(self.port), launch_file],
            stdout=self._log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )

    def wait_for_master(self, timeout: float = 60.0) -> bool:
        import rosgraph

        deadline = time.monotonic() + timeout
        while not rosgraph.is_master_online():
            if time.monotonic() > deadline:
                return False
            time.sleep(0.2)
        return True

    def close(self, keep: bool) -> None:
        """Stop the launch (SIGINT, then SIGKILL after 30 s); remove the work directory unless `keep`."""
        if self._process is not None:
            os.killpg(self._process.pid, signal.SIGINT)
            try:
                self._process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(self._process.pid, signal.SIGKILL)
        if self._log is not None:
            self._log.close()
        if not keep:
            shutil.rmtree(self.work, ignore_errors=True)
