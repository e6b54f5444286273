"""rosbag record as the record phase runs it: the command line for a bag or a prefix, the wait for a first
message before it begins (in simulation, the subject going live), and a child stopped with SIGINT (never
killed) so the chunk being written is closed and indexed."""

from __future__ import annotations

import os
import signal
import subprocess

_UNITS = {"": 1.0, "s": 1.0, "m": 60.0, "h": 3600.0}


def parse_duration(text: str) -> float | None:
    """Seconds of "30", "30s", "2m" or "1h"; None for "" (record until stopped)."""
    text = text.strip()
    if not text:
        return None
    unit = text[-1] if text[-1] in "smh" else ""
    try:
        seconds = float(text[: len(text) - len(unit)]) * _UNITS[unit]
    except ValueError:
        raise ValueError(f"--duration {text!r} is not a duration (30, 30s, 2m, 1h)") from None
    if not seconds > 0 or seconds != seconds or seconds == float("inf"):
        raise ValueError(f"--duration must be a positive time, got {text!r}")
    return seconds


def rosbag_command(bag: str, topics: list, size: int) -> list:
    """The rosbag record command line for ``bag`` (its directory must exist)."""
    if size < 1:
        raise ValueError(f"--size must be at least 1 MB, got {size}")
    if not topics:
        raise ValueError("no topics to record")
    path = os.path.abspath(os.path.expanduser(bag))
    name = ["-O", path] if path.endswith(".bag") else ["-o", path]
    return ["rosbag", "record", *name, "--split", f"--size={size}", "--lz4", *topics]


def run_recording(command: list, duration: float | None) -> int:
    child = subprocess.Popen(command)

    def stop(*_args) -> None:
        if child.poll() is None:
            child.send_signal(signal.SIGINT)

    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)
    try:
        child.wait(timeout=duration)
    except subprocess.TimeoutExpired:
        print(f"record_bag: {duration:.0f} s recorded: stopping", flush=True)
        stop()
    return child.wait()


def wait_for_message(topic: str) -> bool:
    """Whether a first message arrived on ``topic`` (False: stopped before it did, nothing to close)."""
    try:
        waited = subprocess.run(["rostopic", "echo", "-n", "1", "--noarr", topic],
                                stdout=subprocess.DEVNULL, check=False).returncode
    except KeyboardInterrupt:  # stopped before the recording began
        return False
    return waited == 0
