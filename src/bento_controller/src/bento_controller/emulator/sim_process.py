"""The servo-bus emulator in a child process, for clients that busy-wait.

``dynamixel_sdk`` polls its port in a loop while it waits for a reply, and a thread that keeps
dropping and retaking the GIL in short system calls can starve every other thread of its process
for a whole reply timeout. A raw SDK client therefore cannot talk reliably to an emulator thread
next to it; :class:`DynamixelSimProcess` runs the emulator where it cannot be starved.
"""

from __future__ import annotations

import functools
import multiprocessing
import signal
import threading
from typing import Any

from bento_controller.emulator.dynamixel_sim import DynamixelSim
from bento_controller.emulator.pty_port import EmulatedPort


class DynamixelSimProcess(EmulatedPort):
    """A :class:`DynamixelSim` in a child process, driven through a pipe, with the same Python API:
    ``start``, ``stop``, ``port``, ``inject``, ``snapshot``, ``register``, ``set_external_load``,
    ``timing_report``, and ``with``. The arguments are those of :meth:`DynamixelSim.from_arm_config`;
    ``config`` must be a path or a plain mapping (it crosses the pipe).
    """

    _CALLS = ("inject", "snapshot", "register", "set_external_load", "timing_report")

    def __init__(self, config: Any, link: str | None = None, start_timeout: float = 30.0, **options: Any):
        self.link = link
        self._kwargs = {"config": config if isinstance(config, (str, dict)) else str(config), "link": link,
                        **options}
        self._start_timeout = start_timeout
        self._conn: Any = None
        self._process: Any = None
        self._call_lock = threading.Lock()
        self.slave_path: str | None = None

    def __getattr__(self, name: str) -> Any:
        """The emulator's own methods, each a call across the pipe."""
        if name in DynamixelSimProcess._CALLS:
            return functools.partial(self._call, name)
        raise AttributeError(name)

    def start(self) -> str:
        if self._process is not None:
            return self.port
        methods = multiprocessing.get_all_start_methods()
        ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
        parent, child = ctx.Pipe()
        self._process = ctx.Process(target=_run_child, args=(child, self._kwargs), daemon=True)
        self._process.start()
        child.close()
        self._conn = parent
        if not parent.poll(self._start_timeout):
            self.stop()
            raise TimeoutError(f"the emulator process did not start within {self._start_timeout} s")
        reply = parent.recv()
        if reply[0] != "ok":
            self.stop()
            _raise(reply)
        self.slave_path = reply[1]
        return self.port

    def _call(self, name: str, *args: Any, **kwargs: Any) -> Any:
        if self._conn is None:
            raise RuntimeError("the emulator is not started")
        with self._call_lock:
            self._conn.send((name, args, kwargs))
            reply = self._conn.recv()
        if reply[0] != "ok":
            _raise(reply)
        return reply[1]

    def snapshot(self) -> dict[str, Any]:
        snap = self._call("snapshot")
        self.slave_path = snap["port"] or None
        return snap

    def stop(self) -> None:
        if self._conn is not None:
            try:
                with self._call_lock:
                    self._conn.send(("stop", (), {}))
                    if self._conn.poll(5.0):
                        self._conn.recv()
            except (OSError, EOFError):
                pass
            self._conn.close()
            self._conn = None
        if self._process is not None:
            self._process.join(timeout=5.0)
            if self._process.is_alive():
                self._process.terminate()
                self._process.join(timeout=5.0)
            self._process = None


_CHILD_ERRORS: dict[str, type] = {
    "ValueError": ValueError,
    "KeyError": KeyError,
    "FileExistsError": FileExistsError,
    "ConfigError": ValueError,
    "RuntimeError": RuntimeError,
}


def _raise(reply: tuple) -> None:
    _, kind, message = reply
    raise _CHILD_ERRORS.get(kind, RuntimeError)(message)


def _run_child(conn: Any, kwargs: dict[str, Any]) -> None:
    """Body of the :class:`DynamixelSimProcess` child: serve the bus, answer calls until "stop"."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when we stop
    try:
        sim = DynamixelSim.from_arm_config(**kwargs)
        sim.start()
    except Exception as exc:  # report any start-up failure to the parent, whatever it is
        conn.send(("error", type(exc).__name__, str(exc)))
        return
    conn.send(("ok", sim.slave_path))
    try:
        while True:
            try:
                name, args, call_kwargs = conn.recv()
            except (EOFError, OSError):
                return
            if name == "stop":
                conn.send(("ok", None))
                return
            if name not in DynamixelSimProcess._CALLS:
                conn.send(("error", "RuntimeError", f"unknown call {name!r}"))
                continue
            try:
                conn.send(("ok", getattr(sim, name)(*args, **call_kwargs)))
            except (ValueError, KeyError) as exc:
                conn.send(("error", type(exc).__name__, exc.args[0] if exc.args else repr(exc)))
    finally:
        sim.stop()
