"""The pseudo-terminal an emulated servo bus is served on, and the link a client opens instead of it.

What the thread and the process forms of the emulator share: the path a client opens, ``with``
use, and how a pty is made raw and (re)linked, so an unplugged and replugged adapter can be
emulated by closing one pty and linking a fresh one to the same path.
"""

from __future__ import annotations

import contextlib
import os
import tty
from typing import TypeVar

_Port = TypeVar("_Port", bound="EmulatedPort")


class EmulatedPort:
    """The path a client opens, and ``with`` use. Subclasses set ``link`` and ``slave_path`` and
    define ``start``/``stop``."""

    link: str | None
    slave_path: str | None

    @property
    def port(self) -> str:
        """The path a client opens: the link if there is one, else the pty's own name."""
        if self.link:
            return self.link
        if self.slave_path is None:
            raise RuntimeError("the emulator is not started")
        return self.slave_path

    def __enter__(self: _Port) -> _Port:
        self.start()  # type: ignore[attr-defined]
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()  # type: ignore[attr-defined]


def open_raw_pty() -> tuple[int, int, str]:
    """(master, slave, slave path) of a new raw pseudo-terminal; the master does not block."""
    master, slave = os.openpty()
    tty.setraw(master)
    tty.setraw(slave)
    os.set_blocking(master, False)
    return master, slave, os.ttyname(slave)


def close_quietly(*fds: int | None) -> None:
    for fd in fds:
        if fd is not None and fd >= 0:
            with contextlib.suppress(OSError):
                os.close(fd)


def make_link(link: str, target: str) -> None:
    """Point ``link`` at ``target`` in one step; an existing symlink is replaced, any other file is
    left alone and is an error."""
    if os.path.lexists(link) and not os.path.islink(link):
        raise FileExistsError(f"{link} exists and is not a symlink; not replacing it")
    tmp = f"{link}.{os.getpid()}.tmp"
    if os.path.lexists(tmp):
        os.unlink(tmp)
    os.symlink(target, tmp)
    os.replace(tmp, link)


def remove_link(link: str | None) -> None:
    if link and os.path.islink(link):
        with contextlib.suppress(OSError):
            os.unlink(link)
