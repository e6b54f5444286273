"""The clock mapping, the diagnostics rules, the node settings, the emulator's codec and hands."""

from __future__ import annotations

import pytest

from bento_common.diagnostics import ERROR, OK, STALE, WARN
from bento_common.validation import ConfigError
from cyberglove.clock import ClockMapper
from cyberglove.emulator import serial_codec
from cyberglove.emulator.hand import HeldHand, RecordedHand, SyntheticHand
from cyberglove.health import StreamHealth
from cyberglove.joints import GLOVE_18_JOINT_NAMES
from cyberglove.sample import GLOVE_OK, SAMPLE_ERROR, UNPLUGGED
from cyberglove.settings import node_settings


def test_the_clock_follows_the_least_delayed_sample() -> None:
    clock = ClockMapper()
    assert clock.stamp(10.0, 1000.05) == pytest.approx(1000.05)
    assert clock.stamp(10.04, 1000.07) == pytest.approx(1000.07)  # less delay: the offset drops
    assert clock.stamp(10.08, 1000.20) == pytest.approx(1000.11, abs=1e-4)  # more delay: spacing kept
    assert clock.stamp(500.0, 1000.3) == pytest.approx(1000.3)  # the other clock restarted


def test_health_rules() -> None:
    health = StreamHealth("cyberglove: glove stream", "h:1", 25.0, 0.5)
    (status,) = health.statuses(0.0)
    assert status.level == ERROR and "not connected" in status.message
    health.connected = True
    for i in range(26):
        health.sample(i * 0.04)
    (status,) = health.statuses(1.0)
    assert status.level == OK and "25.0 Hz" in status.message
    health.condition_changed(SAMPLE_ERROR, "e s", 0.9)
    health.condition_changed(SAMPLE_ERROR, "e s", 0.95)
    (status,) = health.statuses(1.0)
    assert status.level == WARN and "2 sample errors in the last 10 s" in status.message
    (status,) = health.statuses(1.0)
    assert status.level == WARN  # for the whole error window, not only at the next report
    (status,) = health.statuses(2.0)
    assert status.level == STALE
    health.condition = UNPLUGGED
    (status,) = health.statuses(2.0)
    assert status.level == ERROR and "unplugged" in status.message
    assert "sample errors" in status.message
    assert "sample errors" not in health.statuses(11.0)[0].message  # the error window has passed
    slow = StreamHealth("x", "h", 25.0, 0.5)
    slow.connected = True
    for i in range(11):
        slow.sample(i * 0.1)
    assert slow.statuses(1.0)[0].level == WARN
    slow.condition_changed(SAMPLE_ERROR, "e s", 1.0)
    message = slow.statuses(1.0)[0].message
    assert "rate" in message and "1 sample errors" in message  # every reason is named


def test_node_settings_report_every_problem() -> None:
    assert node_settings({}).host == "10.0.1.120"
    with pytest.raises(ConfigError) as info:
        node_settings({"source": "usb", "port": 0, "duration": -1, "extra": 1})
    text = str(info.value)
    for problem in ("source", "port: 0 needs a port_file", "duration: must be at least 0",
                    "extra: unknown key"):
        assert problem in text
    with pytest.raises(ConfigError, match="serial_port: is required"):
        node_settings({"source": "serial"})


def test_the_emulators_command_parser_takes_any_split() -> None:
    stream = b"?S" + b"t 1152 1\r" + b"G" + b"S" + b"^c" + b"\x03" + b"F\x01" + b"u 1\r" + b"\x7f"
    parser = serial_codec.CommandParser()
    commands = []
    for byte in stream:
        commands += parser.feed(bytes([byte]))
    assert [c.kind for c in commands] == ["query", "line", "read", "stream", "stop", "stop", "filter",
                                          "line", "unknown"]
    assert commands[1].arg == b"t 1152 1\r" and serial_codec.period_from_line(commands[1].arg) == 0.01


def test_sensor_bytes_never_hold_zero() -> None:
    assert serial_codec.sensor_bytes([-1.0, 0.0, 0.5, 1.0, 2.0]) == bytes([1, 1, 128, 254, 254])


def test_hands() -> None:
    synthetic = SyntheticHand(GLOVE_18_JOINT_NAMES)
    index = GLOVE_18_JOINT_NAMES.index("G_IndexMPJ")
    assert synthetic.angles(0.0)[index] == pytest.approx(0.1)
    assert synthetic.angles(2.0)[index] == pytest.approx(1.3)
    recorded = RecordedHand(["G_A", "G_B"], [0.0, 1.0, 2.0], {"G_A": [0.0, 1.0, 0.0]})
    assert recorded.angles(0.5) == [0.5, 0.0]
    assert recorded.angles(2.5) == [0.5, 0.0]  # looped
    held = HeldHand(["G_A"])
    held.set({"G_A": 0.7})
    assert held.angles(0) == [0.7]
    with pytest.raises(ValueError, match="G_Z"):
        held.set({"G_Z": 1.0})


def test_recorded_hand_from_csv(tmp_path) -> None:
    path = tmp_path / "hand.csv"
    path.write_text("time,G_WristPitch\n0,0.0\n1,1.0\n")
    hand = RecordedHand.from_csv(str(path), GLOVE_18_JOINT_NAMES)
    assert hand.angles(0.25)[GLOVE_18_JOINT_NAMES.index("G_WristPitch")] == pytest.approx(0.25)
    path.write_text("time,G_WristPitch\n0,x\n1,1.0\n")
    with pytest.raises(ValueError, match="must be a number"):
        RecordedHand.from_csv(str(path), GLOVE_18_JOINT_NAMES)
    path.write_text("t,other\n0,0\n")
    with pytest.raises(ValueError, match="'time' column"):
        RecordedHand.from_csv(str(path), GLOVE_18_JOINT_NAMES)


def test_a_stream_of_sample_errors_is_named_and_logged_and_warned_without_flipping() -> None:
    """45 s of a sample error every 0.09 s, each followed by a good sample, as the glove feed reports
    them: a handful of named log lines, and one WARN that holds until the errors stop."""
    health = StreamHealth("cyberglove: glove stream", "h:1", 10.0, 0.5, error_window=10.0)
    health.connected = True
    lines, levels = [], []
    assert health.condition_changed(GLOVE_OK, "reading 18 sensors at 100 Hz", 0.0) == (
        True, "glove ok: reading 18 sensors at 100 Hz")
    now = 0.0
    for _ in range(500):
        now += 0.09
        for condition, text in ((SAMPLE_ERROR, "the glove reported a sample error (e s)"),
                                (GLOVE_OK, "reading 18 sensors at 100 Hz")):
            changed, line = health.condition_changed(condition, text, now)
            assert not changed  # neither the error nor the good sample after it is a new condition
            if line:
                lines.append(line)
        health.sample(now)
        levels.append(health.statuses(now)[0].level)
    assert 4 <= len(lines) <= 6, lines  # the first at once, then one per 10 s of the 45
    assert all("sample error" in line for line in lines) and "reading 18" not in " ".join(lines)
    assert "further ones are counted" in lines[0] and lines[1].startswith("glove sample errors: ")
    flips = sum(1 for a, b in zip(levels, levels[1:]) if a != b)
    assert flips == 0 and levels[0] == WARN, levels[:5]
