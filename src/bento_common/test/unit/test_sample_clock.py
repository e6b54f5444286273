"""Stamps follow the lower envelope of arrivals, move by bounded steps, and keep their time line."""

from __future__ import annotations

import random

import pytest

from bento_common.sample_clock import SampleClock


def test_stamps_sit_on_the_smallest_delay_not_the_mean_one():
    rng = random.Random(3)
    clock = SampleClock(200.0)
    for n in range(2000):
        end = 2 * (n + 1)
        clock.update(end, 1000.0 + end / 200.0 + 0.002 + rng.expovariate(1 / 0.004))
    assert clock.time_of(0) == pytest.approx(1000.002, abs=0.001)


def test_a_late_burst_moves_the_stamps_by_at_most_the_slew_of_its_data():
    clock = SampleClock(200.0)
    for n in range(400):
        clock.update(2 * (n + 1), 10.0 + 2 * (n + 1) / 200.0)
    before = clock.time_of(0)
    clock.update(802, 10.0 + 802 / 200.0 + 0.2)
    assert clock.time_of(0) - before == pytest.approx(0.0, abs=0.0005 * 0.01 + 1e-12)


def test_early_data_pulls_the_anchor_back_at_the_catch_up_slew():
    clock = SampleClock(100.0, max_slew=0.0005, catch_up_slew=0.02)
    clock.update(10, 0.1 + 0.05)  # the first read was 50 ms late
    clock.update(110, 1.1)  # one second of data later, on time
    assert clock.t0 == pytest.approx(0.05 - 0.02 * 1.0)
    assert clock.last_residual == pytest.approx(-0.05)


def test_latency_is_taken_off_every_arrival():
    clock = SampleClock(100.0, latency=0.003)
    clock.update(10, 1.1 + 0.003)
    assert clock.time_of(10) == pytest.approx(1.1)
    assert clock.residual(20, 1.2 + 0.003 + 0.01) == pytest.approx(0.01)


def test_the_window_forgets_old_minima():
    clock = SampleClock(100.0, window=1.0, max_slew=1.0)
    clock.update(10, 0.1)
    for k in range(2, 40):  # every later read 20 ms late, for longer than the window
        clock.update(10 * k, 0.1 * k + 0.02)
    assert clock.t0 == pytest.approx(0.02)


def test_forgetting_arrivals_keeps_the_time_line_and_reset_drops_it():
    clock = SampleClock(100.0)
    clock.update(10, 5.1)
    clock.forget_arrivals()
    assert clock.time_of(0) == pytest.approx(5.0)
    clock.reset()
    with pytest.raises(RuntimeError, match="no anchor"):
        clock.time_of(0)


def test_a_clock_at_another_rate_keeps_the_filter_and_no_anchor():
    clock = SampleClock(100.0, window=2.0, max_slew=0.001, catch_up_slew=0.03, latency=0.004)
    clock.update(10, 1.0)
    other = clock.at_rate(200.0)
    assert (other.rate, other.window, other.max_slew, other.catch_up_slew, other.latency) == (
        200.0, 2.0, 0.001, 0.03, 0.004)
    assert other.t0 is None


def test_a_rate_must_be_positive():
    with pytest.raises(ValueError, match="rate must be positive"):
        SampleClock(0.0)
