"""PortLock on a real pseudo-terminal: one holder at a time, and the refusal names the holding process."""

from __future__ import annotations

import os
import pty
import subprocess
import sys

import pytest

from bento_common.errors import EXIT_STARTUP_FAILED, StartupError, exit_status
from bento_common.ports.serial_lock import PortInUseError, PortLock, holder, is_device_path

HOLD = ("import sys; from bento_common.ports.serial_lock import PortLock; "
        "lock = PortLock(sys.argv[1]); lock.acquire(); print('locked', flush=True); sys.stdin.read()")


@pytest.fixture()
def tty():
    master, slave = pty.openpty()
    yield os.ttyname(slave)
    os.close(slave)
    os.close(master)


def test_a_second_lock_in_another_process_is_refused_naming_the_holder(tty):
    proc = subprocess.Popen([sys.executable, "-c", HOLD, tty, "lock-holder-marker"], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE)
    try:
        assert proc.stdout.readline() == b"locked\n"
        with pytest.raises(PortInUseError) as refused:
            PortLock(tty).acquire()
        message = str(refused.value)
        assert message.startswith(f"{tty} is in use by pid {proc.pid} (")
        assert "lock-holder-marker" in message
        assert exit_status(refused.value) == EXIT_STARTUP_FAILED
        assert holder(tty) == f"pid {proc.pid} ({sys.executable} -c {HOLD} {tty} lock-holder-marker)"
    finally:
        proc.stdin.close()
        proc.wait(timeout=10)
    with PortLock(tty) as lock:  # free once the holder has exited
        assert lock.held
    assert not lock.held


def test_two_locks_in_one_process_exclude_each_other_until_released(tty):
    first = PortLock(tty)
    first.acquire()
    with pytest.raises(StartupError, match=f"in use by pid {os.getpid()} "):
        PortLock(tty).acquire()
    first.release()
    first.release()  # twice is harmless
    with PortLock(tty):
        pass


def test_a_missing_device_is_an_os_error_and_urls_are_not_locked(tmp_path):
    with pytest.raises(FileNotFoundError):
        PortLock(str(tmp_path / "ttyNONE")).acquire()
    assert not is_device_path("socket://127.0.0.1:5050")
    url = PortLock("loop://")
    url.acquire()
    assert not url.held
    assert holder(str(tmp_path / "ttyNONE")) is None
