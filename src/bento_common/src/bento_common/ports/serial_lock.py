"""One driver per serial port: an exclusive lock on the device, and the process holding it when taken.

Two drivers on one port corrupt each other's transactions without either noticing. Each driver takes
an advisory ``flock`` (LOCK_EX | LOCK_NB) on the device before it opens the port and holds it while the
port is open; pyserial's ``exclusive=True`` takes the same lock. The lock is taken on a descriptor of
its own, so it works whoever opens the port afterwards (dynamixel_sdk's PortHandler opens its own), and
a refused driver never touches the port (no flush of the running driver's input). A second driver is
refused with :class:`PortInUseError`, a StartupError (exit status 3) naming the port and the holder: the
pid and command line ``/proc/locks`` gives for the lock, or else a process with the device open.
"""

from __future__ import annotations

import contextlib
import fcntl
import os

from bento_common.errors import StartupError


class PortInUseError(StartupError):
    """Another process holds the port's lock."""


def is_device_path(port: str) -> bool:
    """A port that is a file to lock (not a pyserial URL such as ``socket://`` or ``loop://``)."""
    return "://" not in port


def _command_line(pid: int) -> str:
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return f.read().replace(b"\0", b" ").decode(errors="replace").strip()
    except OSError:
        return ""


def _lock_holders(device: os.stat_result) -> list:
    """Pids of the flock/POSIX locks /proc/locks lists on ``device``'s inode."""
    wanted = f"{os.major(device.st_dev):02x}:{os.minor(device.st_dev):02x}:{device.st_ino}"
    pids = []
    with contextlib.suppress(OSError), open("/proc/locks") as locks:
        for line in locks:
            fields = line.split()
            if "->" in fields:  # a waiter, not a holder
                continue
            if len(fields) >= 6 and fields[5] == wanted and fields[4].isdigit():
                pids.append(int(fields[4]))
    return pids


def _openers(real_path: str) -> list:
    """Pids of the other processes with a descriptor open on ``real_path``."""
    pids = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit() or int(entry) == os.getpid():
            continue
        with contextlib.suppress(OSError):
            for fd in os.listdir(f"/proc/{entry}/fd"):
                with contextlib.suppress(OSError):
                    if os.readlink(f"/proc/{entry}/fd/{fd}") == real_path:
                        pids.append(int(entry))
                        break
    return pids


def holder(port: str) -> str | None:
    """``pid N (command line)`` of the process holding ``port``'s lock, or None when none is found."""
    real_path = os.path.realpath(port)
    try:
        pids = _lock_holders(os.stat(real_path)) or _openers(real_path)
    except OSError:
        return None
    for pid in pids:
        command = _command_line(pid)
        if command:
            return f"pid {pid} ({command})"
    return f"pid {pids[0]}" if pids else None


class PortLock:
    """The exclusive lock on one serial device, held from :meth:`acquire` to :meth:`release`."""

    def __init__(self, port: str) -> None:
        self.port = port
        self._fd: int | None = None

    @property
    def held(self) -> bool:
        return self._fd is not None

    def acquire(self) -> None:
        """Take the lock; OSError when the device is not there, PortInUseError when another process has it."""
        if self._fd is not None or not is_device_path(self.port):
            return
        fd = os.open(self.port, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK | os.O_CLOEXEC)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            who = holder(self.port)
            by = f"by {who}" if who else "by another process (its pid could not be found)"
            raise PortInUseError(f"{self.port} is in use {by}: one driver per port; stop it first, or "
                            f"give this driver another port") from None
        except OSError:
            os.close(fd)
            raise
        self._fd = fd

    def release(self) -> None:
        fd, self._fd = self._fd, None
        if fd is not None:
            with contextlib.suppress(OSError):
                os.close(fd)

    def __enter__(self) -> PortLock:
        self.acquire()
        return self

    def __exit__(self, *_exc: object) -> None:
        self.release()
