"""The bento_trigno command loop: live commands, stale EMG, rejected batches, reconfigure."""

from __future__ import annotations

import os

import numpy as np
import pytest

from bento_common.diagnostics import OK, WARN
from bento_teleop.mapping.emg_config import load_mapping
from bento_teleop.mapping.trigno_loop import RECONFIGURE_SLOTS, TrignoCommandLoop

PRESET = os.path.join(os.path.dirname(__file__), "..", "..", "config", "bento_trigno.yaml")
RATE = 2000.0
FRAME = 27
IDS = list(range(1, 17))


def frame(amplitudes: dict, index: int) -> np.ndarray:
    """One 13.5 ms frame of 16-channel square-wave EMG; amplitudes by sensor number [V]."""
    signs = np.where((np.arange(FRAME) + index * FRAME) % 2 == 0, 1.0, -1.0)
    data = np.zeros((FRAME, 16), dtype=np.float32)
    for sensor, amplitude in amplitudes.items():
        data[:, sensor - 1] = signs * amplitude
    return data.ravel()


def stream(loop: TrignoCommandLoop, amplitudes: dict, frames: int, t0: float = 0.0, start: int = 0) -> float:
    t = t0
    for k in range(frames):
        t = t0 + k * FRAME / RATE
        assert loop.on_batch(
            frame(amplitudes, start + k), FRAME, IDS, (start + k) * FRAME, RATE, t, t + 0.001
        )
    return t + 0.001


@pytest.fixture
def loop():
    return TrignoCommandLoop(load_mapping(PRESET))


def test_no_emg_yet_gives_zero(loop):
    command = loop.command(0.0)
    assert command.names == ["elbow_flexion"]
    assert not command.live
    np.testing.assert_array_equal(command.velocities, [0.0])


def test_biceps_positive_triceps_negative(loop):
    now = stream(loop, {1: 0.0006, 2: 0.0006}, 20)
    up = loop.command(now)
    assert up.live and up.velocities[0] > 0.3
    assert up.emg_time == pytest.approx((19 * FRAME + FRAME - 1) / RATE)
    now = stream(loop, {3: 0.0006, 4: 0.0006}, 20, t0=now, start=20)
    assert loop.command(now).velocities[0] < -0.3


def test_stale_emg_zeroes_and_restarts_from_rest(loop):
    now = stream(loop, {1: 0.001, 2: 0.001}, 20)
    assert loop.command(now).velocities[0] > 0
    stalled = loop.command(now + loop.mapping.stale_timeout + 0.01)
    assert not stalled.live and stalled.velocities[0] == 0.0
    assert loop.stalls == 1
    np.testing.assert_array_equal(loop.mapping.smoothed, np.zeros(4))
    # One quiet frame after the stall: no leftover activation.
    later = now + 1.0
    loop.on_batch(frame({}, 0), FRAME, IDS, 20 * FRAME, RATE, later, later)
    assert loop.command(later).velocities[0] == 0.0 and loop.live


def test_bad_batches_are_rejected_and_counted(loop):
    assert not loop.on_batch(np.zeros(10), FRAME, IDS, 0, RATE, 0.0, 0.0)
    assert "10 values" in loop.last_error
    bad = frame({1: 0.001}, 0)
    bad[16 * 3] = np.nan  # sensor 1 (biceps_1), sample 3
    assert not loop.on_batch(bad, FRAME, IDS, 0, RATE, 0.0, 0.0)
    assert "NaN" in loop.last_error
    assert not loop.on_batch(np.zeros(FRAME * 2), FRAME, [7, 8], 0, RATE, 0.0, 0.0)
    assert "sensors [1, 2, 3, 4]" in loop.last_error
    assert loop.rejected == 3 and loop.batches == 0
    assert not loop.command(0.0).live  # rejected batches are not fresh EMG


def test_sample_discontinuities_are_counted(loop):
    stream(loop, {}, 3)
    loop.on_batch(frame({}, 0), FRAME, IDS, 10 * FRAME, RATE, 1.0, 1.0)
    assert loop.discontinuities == 1 and loop.samples == 4 * FRAME


def test_reconfigure_applies_and_refuses_invalid(loop):
    values = RECONFIGURE_SLOTS.values(loop.mapping, 16)
    assert RECONFIGURE_SLOTS.count({"ch0_gain": 1, "ch15_max": 2, "groups": {}}) == 16
    assert values["ch0_gain"] == 1000.0 and "ch4_gain" not in values
    request = dict(values, ch0_threshold=0.2, ch1_max=0.01)
    accepted, errors = RECONFIGURE_SLOTS.apply(loop.mapping, request, 16)
    assert loop.mapping.channels[0].threshold == 0.2
    assert loop.mapping.channels[1].maximum == 1.0  # refused: max below threshold
    assert accepted["ch1_max"] == 1.0
    assert len(errors) == 1 and "biceps_2" in errors[0]


def test_diagnostics_status_follows_the_stream(loop):
    assert (loop.status(0.0).level, loop.status(0.0).message) == (WARN, "waiting for EMG on /trigno/emg")
    end = stream(loop, {1: 0.001, 2: 0.001}, 10)
    loop.command(end)
    status = loop.status(end)
    assert (status.level, status.message) == (OK, "proportional control active")
    values = dict(status.values)
    assert values["batches"] == "10" and values["samples"] == str(10 * FRAME)
    assert float(values["command elbow_flexion [rad/s]"]) > 0.0
    assert not loop.on_batch([float("nan")] * FRAME * 16, FRAME, IDS, 10 * FRAME, RATE, end, end)
    rejected = loop.status(end)
    assert (rejected.level, rejected.message) == (WARN, "proportional control active; 1 EMG batches rejected")
    assert loop.status(end).level == OK  # reported once, at the next status
    loop.command(end + 1.0)
    assert loop.status(end + 1.0).message.startswith("no EMG for 1.0 s: zero velocity")
