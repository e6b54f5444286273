"""Indices across reconnections, and loss found from the EMG characteristics' order and from time.

The stamps themselves are bento_common's SampleClock, tested there."""

from __future__ import annotations

import pytest

from myo_ros.client.stream_counter import StreamCounter

RAW = (0x2B, 0x2E, 0x31, 0x34)


def test_a_skipped_characteristic_is_two_lost_samples():
    counter = StreamCounter(200.0, 2)
    counter.new_session(sequence=RAW)
    t = 0.0
    firsts = []
    for n, handle in enumerate([*RAW, RAW[0], RAW[2], RAW[3]]):  # RAW[1] of the second round lost
        t = (n + 1) * 0.01 + (0.01 if n >= 5 else 0)
        firsts.append(counter.push(2, t, handle))
    assert [f for f, _ in firsts] == [0, 2, 4, 6, 8, 12, 14]
    assert firsts[5][1] == 2
    assert counter.lost == 2 and counter.gaps == 1 and counter.received == 14


def test_a_long_silence_is_counted_in_whole_rounds():
    counter = StreamCounter(200.0, 2, gap_threshold=0.25)
    counter.new_session(sequence=RAW)
    for n in range(40):
        counter.push(2, (n + 1) * 0.01, RAW[n % 4])
    # One second of notifications (100 of them, 25 rounds) never arrives; the order cannot tell.
    first, missed = counter.push(2, 41 * 0.01 + 1.0, RAW[40 % 4])
    assert missed == 200 and first == 80 + 200


def test_without_an_order_loss_is_found_from_time_only():
    counter = StreamCounter(50.0, 1, gap_threshold=0.25)
    counter.new_session()
    for n in range(100):
        counter.push(1, (n + 1) / 50.0)
    first, missed = counter.push(1, 101 / 50.0 + 0.5)
    assert missed == 25 and first == 125
    # Ordinary jitter is not loss.
    _, missed = counter.push(1, 127 / 50.0 + 0.1)
    assert missed == 0


def reconnected_after_ten_samples() -> StreamCounter:
    """A 50 Hz stream that delivered samples 0-9 from t = 5 s, then reconnected."""
    counter = StreamCounter(50.0, 1)
    counter.new_session()
    for n in range(10):
        counter.push(1, 5.0 + (n + 1) / 50.0)
    counter.new_session()
    return counter


def test_after_a_reconnection_the_index_resumes_where_the_elapsed_time_puts_it():
    counter = reconnected_after_ten_samples()
    first, missed = counter.push(1, 100.0 + 0.005)
    assert first == round((100.0 - 5.0) * 50) - 1 and missed == first - 10
    assert counter.lost == missed and counter.gaps == 1
    # The clock takes the new stream's arrivals as they are.
    assert counter.stamp(first) == pytest.approx(100.005 - 1 / 50.0, abs=1e-9)


def test_a_quick_reconnection_loses_nothing_it_does_not_have_to():
    counter = reconnected_after_ten_samples()
    first, missed = counter.push(1, 5.0 + 10.5 / 50.0)  # earlier than sample 10 could end
    assert (first, missed) == (10, 0)
