"""Sample framing, plausibility, the sample clock, loss accounting and batching."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from delsys_trigno.client.settings import StreamerConfig
from delsys_trigno.client.stream import Batcher, SampleFramer, count_implausible, out_of_range
from delsys_trigno.protocol import AUX_SAMPLES_PER_FRAME, FRAME_INTERVAL

RATE = 2000.0
FRAME = 27
SHIPPED = StreamerConfig()  # the stamp filter and gap settings of config/trigno.yaml


def emg_rows(n: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-0.011, 0.011, (n, 16)).astype("<f4")


def test_every_single_and_double_cut_gives_the_same_samples() -> None:
    rows = emg_rows(4)
    data = rows.tobytes()
    assert len(data) == 4 * 64
    singles = ((c,) for c in range(len(data) + 1))
    for cuts in itertools.chain(singles, itertools.combinations(range(0, 257, 3), 2)):
        framer = SampleFramer(16)
        bounds = [0, *cuts, len(data)]
        out = [framer.feed(data[a:b]) for a, b in zip(bounds, bounds[1:])]
        got = np.concatenate(out)
        np.testing.assert_array_equal(got, rows)
        assert framer.samples == 4
        assert framer.partial_bytes == 0


def test_byte_by_byte_only_yields_whole_samples() -> None:
    rows = emg_rows(3)
    framer = SampleFramer(16)
    sizes = [len(framer.feed(bytes([b]))) for b in rows.tobytes()]
    assert sum(sizes) == 3
    assert [i for i, s in enumerate(sizes) if s] == [63, 127, 191]


def test_a_partial_last_sample_is_reported_not_shifted() -> None:
    rows = emg_rows(2)
    framer = SampleFramer(16)
    got = framer.feed(rows.tobytes() + b"\x01\x02\x03")
    assert len(got) == 2
    assert framer.partial_bytes == 3
    assert framer.reset() == 3
    # After the reset, the next connection's samples start cleanly.
    np.testing.assert_array_equal(framer.feed(rows.tobytes()), rows)


def test_aux_and_big_endian_layouts() -> None:
    acc = np.random.default_rng(1).normal(0, 1, (2, 48))
    framer = SampleFramer(48, byteorder=">")
    np.testing.assert_allclose(framer.feed(acc.astype(">f4").tobytes()), acc, rtol=1e-6)


def test_misaligned_emg_is_implausible_and_aligned_emg_is_not() -> None:
    rows = emg_rows(200, seed=3)
    assert count_implausible(rows) == 0 and out_of_range(rows, 0.011)[0] == 0
    data = rows.tobytes()
    for shift in (1, 2, 3):
        shifted = SampleFramer(16).feed(data[shift:])
        rejected = [count_implausible(shifted[k : k + 1]) or out_of_range(shifted[k : k + 1], 0.011)[0]
                    for k in range(len(shifted))]
        assert all(rejected), shift  # every misaligned sample is withheld, one way or the other
        for frame in range(0, len(shifted) - FRAME, FRAME):  # and every frame read is seen as misaligned
            assert count_implausible(shifted[frame : frame + FRAME]) > 0, (shift, frame)
    assert count_implausible(np.array([[np.nan] * 16], dtype=np.float32)) == 1
    assert count_implausible(np.zeros((5, 16), dtype=np.float32)) == 0


def test_emg_beyond_the_sensor_range_is_out_of_range_per_channel_not_misaligned() -> None:
    rows = emg_rows(27, seed=4)
    rows[::2, [0, 1]] = 1000.0
    rows[1::2, [0, 1]] = -1000.0
    rows[3, 5] = 0.0111  # just beyond +-11 mV
    assert count_implausible(rows) == 0  # aligned: no session restart would help
    samples, per_channel = out_of_range(rows, 0.011)
    assert samples == 27
    assert per_channel.tolist() == [27, 27, 0, 0, 0, 1] + [0] * 10
    assert out_of_range(np.empty((0, 16), dtype=np.float32), 0.011)[0] == 0


def test_clock_stamps_follow_the_counter_despite_jitter() -> None:
    rng = np.random.default_rng(5)
    clock = SHIPPED.clock(RATE)
    true_t0 = 1000.0
    errors = []
    stamps = []
    for k in range(3000):  # 40 s of frames
        end = (k + 1) * FRAME
        acquired = true_t0 + end / RATE
        arrival = acquired + 0.0002 + rng.exponential(0.003)  # a small floor, then jitter
        clock.update(end, arrival)
        stamps.append(clock.time_of(k * FRAME))
        if k > 500:
            errors.append(clock.time_of(k * FRAME) - (true_t0 + k * FRAME / RATE))
    assert np.all(np.diff(stamps) > 0)
    assert np.max(np.abs(errors)) < 0.001
    np.testing.assert_allclose(np.diff(stamps)[600:], FRAME / RATE, atol=FRAME / RATE * 0.003)


def test_clock_follows_a_drifting_base_station_crystal() -> None:
    clock = SHIPPED.clock(RATE)
    drift = 100e-6  # the base station's clock is 100 ppm slow
    for k in range(20000):
        end = (k + 1) * FRAME
        clock.update(end, 50.0 + end / RATE * (1 + drift) + 0.0005)
    truth = 50.0 + 20000 * FRAME / RATE * (1 + drift)
    assert abs(clock.time_of(20000 * FRAME) - truth) < 0.002


def test_clock_recovers_slowly_from_a_late_first_arrival() -> None:
    clock = SHIPPED.clock(RATE)
    clock.update(FRAME, FRAME / RATE + 0.050)  # the first frame arrives 50 ms late
    first = clock.t0
    previous = clock.time_of(0)
    for k in range(1, 5000):
        end = (k + 1) * FRAME
        clock.update(end, end / RATE)
        stamp = clock.time_of(k * FRAME)
        assert stamp > previous
        previous = stamp
    assert first == pytest.approx(0.050)
    assert abs(clock.t0) < 1e-6


def test_a_loaded_computer_barely_moves_the_stamps() -> None:
    clock = SHIPPED.clock(RATE)
    frame = FRAME / RATE
    worst = 0.0
    for k in range(4000):  # 54 s; from 20 s to 30 s every frame is read 5 ms late
        end = (k + 1) * FRAME
        late = 0.005 if 20.0 < k * frame < 30.0 else 0.0
        clock.update(end, end / RATE + 0.0003 + late)
        worst = max(worst, abs(clock.time_of(k * FRAME) - (k * FRAME / RATE + 0.0003)))
    # Only the 5 s beyond the window, at max_slew.
    assert worst < SHIPPED.max_slew * SHIPPED.clock_window + 1e-4
    assert abs(clock.time_of(0) - 0.0003) < 1e-6  # and back as soon as data is on time again


def test_tracker_counts_lost_frames_but_not_a_delivered_backlog() -> None:
    tracker = SHIPPED.tracker(RATE, FRAME)
    t = 10.0
    frame = FRAME / RATE
    for k in range(100):
        assert tracker.push(FRAME, t + (k + 1) * frame) == [(k * FRAME, 0)]
    # A 1 s network stall whose backlog arrives in two bursts: held, then released without a gap.
    assert tracker.push(FRAME * 40, t + 175 * frame) == []
    assert tracker.held == 40 * FRAME
    assert tracker.push(FRAME * 35, t + 175 * frame + 0.002) == [(100 * FRAME, 0), (140 * FRAME, 0)]
    assert tracker.dropped == 0
    # 40 frames never sent: the stream stays late, so after gap_confirm a gap of 40 frames is declared.
    for k in range(216, 220):  # held while 4 frames (40.5 ms < gap_confirm) arrive late
        assert tracker.push(FRAME, t + k * frame) == []
    released = tracker.push(FRAME, t + 220 * frame)
    assert released == [(215 * FRAME, 40 * FRAME)] + [((215 + i) * FRAME, 0) for i in range(1, 5)]
    assert tracker.dropped == 40 * FRAME and tracker.gaps == 1
    assert tracker.stamp(215 * FRAME) == pytest.approx(t + 215 * frame, abs=1e-3)


def test_a_late_wake_up_after_lost_frames_does_not_shift_the_gap() -> None:
    """The read that ends the wait for a gap can come late (the computer was busy): the least late
    of the held reads measures the gap, so it is still a whole number of frames and exact."""
    tracker = SHIPPED.tracker(RATE, FRAME)
    t = 10.0
    frame = FRAME / RATE
    for k in range(100):
        tracker.push(FRAME, t + (k + 1) * frame)
    # Frames 100-139 were never sent. Four reads come on time and are held (40.5 ms < gap_confirm);
    # the fifth, which ends the wait, comes 9 ms late (more than half a frame).
    for k in range(141, 145):
        assert tracker.push(FRAME, t + k * frame + 0.0002) == []
    released = tracker.push(FRAME, t + 145 * frame + 0.009)
    assert released[0] == (140 * FRAME, 40 * FRAME)
    assert [first for first, _ in released] == [(140 + i) * FRAME for i in range(5)]
    assert tracker.dropped == 40 * FRAME


def test_a_backlog_trickling_in_faster_than_real_time_is_not_a_gap() -> None:
    tracker = SHIPPED.tracker(RATE, FRAME)
    frame = FRAME / RATE
    for k in range(100):
        tracker.push(FRAME, (k + 1) * frame)
    # The sender stalled for 1.1 s, then sends its 82 waiting frames one by one, 2.5 ms apart.
    released = []
    t = 100 * frame + 1.1
    for k in range(100, 182):
        released += tracker.push(FRAME, t + (k - 100) * 0.0025)
    # ... and is back on its pace.
    for k in range(182, 190):
        released += tracker.push(FRAME, (k + 1) * frame + 0.001)
    assert [first for first, _ in released] == [k * FRAME for k in range(100, 190)]
    assert tracker.dropped == 0 and tracker.gaps == 0


def test_tracker_flush_releases_held_reads_at_session_end() -> None:
    tracker = SHIPPED.tracker(RATE, FRAME)
    frame = FRAME / RATE
    for k in range(10):
        tracker.push(FRAME, (k + 1) * frame)
    assert tracker.push(FRAME, 1.0 + 11 * frame) == []
    first, missed = tracker.flush()[0]
    assert missed == round(1.0 / frame) * FRAME
    assert first == 10 * FRAME + missed
    assert tracker.flush() == []


def session_reads(tracker, rate: float, per_frame: int, first_frame: int, delays) -> list:
    """Push one read per frame of a new session starting at `first_frame`, each `delay` after its frame."""
    frame = per_frame / rate
    released = []
    for k, delay in enumerate(delays):
        released += tracker.push(per_frame, (first_frame + k + 1) * frame + delay)
    return released


def test_tracker_places_a_new_session_on_the_same_time_line() -> None:
    tracker = SHIPPED.tracker(RATE, FRAME)
    frame = FRAME / RATE
    for k in range(10):
        tracker.push(FRAME, (k + 1) * frame)
    tracker.new_session()
    assert tracker.push(FRAME, 2.0 + 10 * frame) == []  # held for gap_confirm, or until the session ends
    [(first, missed)] = tracker.flush()
    assert first % FRAME == 0 and abs(first - (2.0 * RATE + 9 * FRAME)) <= FRAME / 2
    assert missed == first - 10 * FRAME
    assert tracker.stamp(first) == pytest.approx(2.0 + 9 * frame, abs=FRAME / RATE)


@pytest.mark.parametrize(("rate", "per_frame"), [(RATE, FRAME), (AUX_SAMPLES_PER_FRAME / FRAME_INTERVAL, 2)])
def test_a_session_after_a_reconnect_starts_exactly_on_a_frame(rate: float, per_frame: int) -> None:
    """38 frames lost while reconnecting are 38 frames, even when the first read comes a little late."""
    tracker = SHIPPED.tracker(rate, per_frame)
    frame = per_frame / rate
    for k in range(10):
        tracker.push(per_frame, (k + 1) * frame + 0.0002)  # the lowest network delay: 0.2 ms
    tracker.new_session()
    # The new session starts with frame 48 of the base station's clock; its first read is 0.5 ms late.
    released = session_reads(tracker, rate, per_frame, 48, [0.0007] * 6)
    assert released[0] == (48 * per_frame, 38 * per_frame)
    assert released[1:] == [((48 + k) * per_frame, 0) for k in range(1, len(released))]
    assert tracker.dropped == 38 * per_frame and tracker.gaps == 1


def test_a_loaded_computer_delaying_the_first_reads_does_not_shift_the_session() -> None:
    tracker = SHIPPED.tracker(RATE, FRAME)
    frame = FRAME / RATE
    for k in range(10):
        tracker.push(FRAME, (k + 1) * frame + 0.0002)
    tracker.new_session()
    # The first two reads come 9 ms and 12 ms late (more than half a frame), the third on time.
    released = session_reads(tracker, RATE, FRAME, 48, [0.009, 0.012, 0.0004, 0.003, 0.0005, 0.0004])
    assert released[0] == (48 * FRAME, 38 * FRAME)


def test_a_session_cut_inside_a_frame_resumes_on_the_next_frame() -> None:
    tracker = SHIPPED.tracker(RATE, FRAME)
    frame = FRAME / RATE
    for k in range(10):
        tracker.push(FRAME, (k + 1) * frame)
    tracker.push(FRAME - 5, 11 * frame)  # the connection closed inside frame 10
    tracker.new_session()
    released = session_reads(tracker, RATE, FRAME, 11, [0.0001] * 5)  # frame 11, right away
    assert released[0] == (11 * FRAME, 5)


def test_batcher_cuts_fixed_batches_and_never_spans_a_gap() -> None:
    batcher = Batcher(27)
    rows = np.arange(100 * 2, dtype=np.float32).reshape(100, 2)
    out = batcher.add(0, rows[:40]) + batcher.add(40, rows[40:60])
    assert [(f, len(b)) for f, b in out] == [(0, 27), (27, 27)]
    np.testing.assert_array_equal(out[1][1], rows[27:54])
    out = batcher.add(100, rows[60:90])
    assert [(f, len(b)) for f, b in out] == [(54, 6), (100, 27)]
    assert [(f, len(b)) for f, b in batcher.flush()] == [(127, 3)]
    with pytest.raises(ValueError):
        Batcher(0)
