"""A private ROS master and roslaunch children on it, stopped cleanly whatever happens.

A run started from the command line (an experiment, a benchmark, a test of a launch file) must never
reach a lab's running master (it would drive that lab's arm) nor collide with another run on the same
machine: it starts ``roscore`` on a free port and points every child at it. Each child runs in its own
session, so a Ctrl-C in the terminal reaches only the run, which then stops its children in order:
SIGINT (roslaunch's own clean shutdown: nodes get SIGINT, a recorder closes its bag), SIGKILL of the
whole process group only if that does not end it. Each child's output goes to a log file, whose failing
lines are quoted when a phase goes wrong.
"""

from __future__ import annotations

import contextlib
import os
import re
import signal
import socket
import subprocess
import time
from typing import Callable, Sequence

#: roslaunch and node output that means a phase cannot succeed (a node that exited with an error or could
#: not start, a refusal, a launch-file error)
FAILURE = re.compile(r"process has died \[pid|refusing to start|\[FATAL\]|RLException|"
                     r"ERROR: cannot launch node")
#: roslaunch's line once a required node has ended: what follows is the launch shutting down
SHUTDOWN = "Initiating shutdown!"


class LaunchError(RuntimeError):
    """A child could not be started or did not end in time; the message says where its log is."""


class StopRequest(BaseException):
    """SIGINT or SIGTERM reached the run."""


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port nothing listens on now (the kernel's pick), for a master or a server of one's own."""
    with socket.socket() as sock:
        sock.bind((host, 0))
        return int(sock.getsockname()[1])


def tail(path: str, lines: int = 15) -> str:
    try:
        with open(path, errors="replace") as log:
            return "".join(log.readlines()[-lines:])
    except OSError:
        return ""


def _default_signals() -> None:
    """In the child before it runs: SIGINT and SIGTERM at their defaults, even where this process was
    started with them ignored (a background job of a shell), so that :meth:`Child.stop` reaches it."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


class Child:
    """One child process in its own session, its output in ``log_path``."""

    def __init__(self, name: str, argv: Sequence[str], log_path: str, env: dict) -> None:
        self.name = name
        self.argv = list(argv)
        self.log_path = log_path
        with open(log_path, "ab") as log:  # the child keeps its own descriptor
            self.process = subprocess.Popen(self.argv, stdout=log, stderr=subprocess.STDOUT, env=env,
                                            start_new_session=True, preexec_fn=_default_signals)

    def running(self) -> bool:
        return self.process.poll() is None

    def output(self) -> str:
        try:
            with open(self.log_path, errors="replace") as log:
                return log.read()
        except OSError:
            return ""

    def failures(self) -> list:
        """The lines of the output that mean the phase failed, up to the launch's own shutdown (the nodes
        it stops then may exit with a signal's status)."""
        found = []
        for line in self.output().splitlines():
            if SHUTDOWN in line:
                break
            if FAILURE.search(line):
                found.append(line.strip())
        return found

    def stop(self, timeout: float = 30.0) -> int | None:
        """SIGINT to the child's process group, SIGKILL after ``timeout``; returns the exit status.

        Whatever of the group outlives the child (a process that ignores SIGINT) is killed too."""
        if self.running():
            try:
                os.killpg(self.process.pid, signal.SIGINT)
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                self._kill_group()
                self.process.wait()
            except ProcessLookupError:
                self.process.wait()
        self._kill_group()
        return self.process.returncode

    def _kill_group(self) -> None:
        with contextlib.suppress(ProcessLookupError, PermissionError):  # the group is empty
            os.killpg(self.process.pid, signal.SIGKILL)

    def wait(self, timeout: float, check: Callable[[], None] | None = None, every: float = 0.5) -> int:
        """Wait for the child to end by itself within ``timeout`` s; ``check`` (called every ``every`` s)
        raises to give up early. On a timeout or a raise the child is stopped."""
        deadline = time.monotonic() + timeout
        try:
            while self.running():
                if time.monotonic() > deadline:
                    raise LaunchError(f"{self.name} did not end within {timeout:.0f} s; its log, "
                                      f"{self.log_path}, ends:\n{tail(self.log_path)}")
                if check is not None:
                    check()
                time.sleep(every)
        except BaseException:
            self.stop()
            raise
        return self.process.returncode


class PrivateMaster:
    """``roscore`` on a free port; ``env`` is the environment of every child that must use it."""

    def __init__(self, log_dir: str, host: str = "127.0.0.1", env: dict | None = None) -> None:
        self.port = free_port(host)
        self.uri = f"http://{host}:{self.port}"
        os.makedirs(log_dir, exist_ok=True)
        self.env = dict(os.environ, **(env or {}), ROS_MASTER_URI=self.uri, ROS_LOG_DIR=log_dir)
        if not (os.environ.get("ROS_IP") or os.environ.get("ROS_HOSTNAME")):
            self.env["ROS_HOSTNAME"] = host
        self.core: Child | None = None
        self.log_dir = log_dir

    def start(self, timeout: float = 60.0) -> None:
        log = os.path.join(self.log_dir, "roscore.log")
        self.core = Child("roscore", ["roscore", "-p", str(self.port)], log, self.env)
        deadline = time.monotonic() + timeout
        while not self.online():
            if not self.core.running():
                raise LaunchError(f"roscore on port {self.port} exited: {tail(self.core.log_path)}")
            if time.monotonic() > deadline:
                raise LaunchError(f"roscore on port {self.port} did not come up within {timeout:.0f} s")
            time.sleep(0.2)

    def online(self) -> bool:
        import rosgraph

        return bool(rosgraph.is_master_online(self.uri))

    def launch(self, name: str, package: str, launch_file: str, args: dict) -> Child:
        """``roslaunch package launch_file k:=v ...`` on this master; output in ``<log_dir>/<name>.log``.

        ``package`` may be empty when ``launch_file`` is a path."""
        argv = ["roslaunch", "--skip-log-check", *([package] if package else []), launch_file]
        argv += [f"{k}:={v}" for k, v in args.items()]
        return self.spawn(name, argv)

    def spawn(self, name: str, argv: Sequence[str]) -> Child:
        """Any command as a client of this master; output in ``<log_dir>/<name>.log``."""
        return Child(name, argv, os.path.join(self.log_dir, name + ".log"), self.env)

    def stop(self) -> None:
        """Stop roscore, and its rosmaster with it: roslaunch runs the master in a session of its own, out
        of roscore's process group, so a roscore that had to be killed would leave the master serving."""
        if self.core is None:
            return
        pid = self._master_pid()
        self.core.stop(timeout=15.0)
        if pid is not None and not self._offline_within(5.0):
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.kill(pid, signal.SIGKILL)
            self._offline_within(5.0)

    def _master_pid(self) -> int | None:
        import rosgraph

        try:
            return int(rosgraph.Master("/bento_launcher", master_uri=self.uri).getPid())
        except (OSError, rosgraph.MasterException):  # no master answering: nothing of it to stop
            return None

    def _offline_within(self, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while self.online():
            if time.monotonic() > deadline:
                return False
            time.sleep(0.05)
        return True


def on_signals(handler: Callable[[int, object], None]) -> dict:
    """Install ``handler`` for SIGINT and SIGTERM; returns the previous handlers for :func:`restore`."""
    return {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}


def restore(previous: dict) -> None:
    for sig, handler in previous.items():
        signal.signal(sig, handler)


def raise_stop_requested(signum: int, _frame: object) -> None:
    raise StopRequest(signal.Signals(signum).name)


class StopSignals:
    """SIGINT and SIGTERM recorded from ``with`` on (so one that comes while a command line is still
    starting is not lost), the previous handlers back on leaving.

    The handler only records the signal: taking a lock inside a signal handler (``Event.set``) can
    deadlock against the main thread holding it, so :meth:`wait` polls the record instead.
    """

    def __init__(self) -> None:
        self.received: list = []
        self._previous: dict = {}

    def __enter__(self) -> StopSignals:
        self._previous = on_signals(lambda signum, _frame: self.received.append(signum))
        return self

    def __exit__(self, *_exc: object) -> None:
        restore(self._previous)

    def wait(self, poll: float = 0.1) -> int:
        """Block until a signal has come (at once if one already has); return the first."""
        while not self.received:
            time.sleep(poll)
        return self.received[0]


def wait_for_stop_signal(poll: float = 0.1) -> int:
    """Block until SIGINT or SIGTERM arrives (a command line's Ctrl-C, a launcher's stop); return it.

    The previous handlers are back on return, so the caller's clean-up runs as if no signal came.
    """
    with StopSignals() as signals:
        return signals.wait(poll)


def serve_until_stop_signal(banner: str, stop: Callable[[], None]) -> None:
    """An emulator's command line once its emulator runs: say where it serves (a launcher or a reader waits
    for that line), serve until Ctrl-C or a launcher's stop, then `stop` it whatever happened."""
    try:
        print(banner, flush=True)
        wait_for_stop_signal()
    finally:
        stop()


# roslaunch's report of a required node's end, over two lines: the first names the node, the second
# (which does not) its pid and exit code, or that it finished cleanly
_REQUIRED_DIED = re.compile(r"REQUIRED process \[([^\]]+)\] has died!")
_DIED = re.compile(r"process has died \[pid (\d+), exit code (-?\d+)")
_FINISHED = "process has finished cleanly"


class RequiredWatcher:
    """Reads roslaunch's output line by line; ``ended`` is (node, pid, exit code) of the required node
    whose end shut the launch down (pid None and code 0 for a clean finish), else None."""

    def __init__(self) -> None:
        self.ended: tuple | None = None
        self._node: str | None = None

    def feed(self, line: str) -> None:
        if self.ended is not None:
            return
        if self._node is None:
            required = _REQUIRED_DIED.search(line)
            self._node = required.group(1) if required else None
            return
        died = _DIED.search(line)
        if died:
            self.ended = (self._node, int(died.group(1)), int(died.group(2)))
        elif _FINISHED in line:
            self.ended = (self._node, None, 0)


def exit_status_of(code: int) -> int:
    """A shell's exit status for a node's exit code as roslaunch gives it (-N: killed by signal N)."""
    return 128 - code if code < 0 else min(code, 255)
