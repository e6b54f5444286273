"""Sample indices and stamps from the armband's sample clock rather than from arrival times.

BLE delivers notifications in bursts (one or more per 7.5 ms connection event) and the host adds
scheduling delay, so an arrival time is the sample's time plus a delay that is never negative.
Sample k is stamped t0 + k / rate by bento_common's SampleClock, which follows the lower envelope of
(arrival - k / rate); this module keeps each stream's global index and finds what was lost.
"""

from __future__ import annotations

import math

from bento_common.sample_clock import SampleClock


class StreamCounter:
    """A stream's global sample index across reconnections, its losses, and its stamps.

    Loss is found two ways: exactly, from the order of the four raw-EMG characteristics (the
    armband sends EmgData0..3 in turn, so a skipped handle is a lost notification), and, for what
    the order cannot show, from time: data arriving later than the clock predicts by more than
    `gap_threshold` is counted as the whole packets that fit in the delay. After a reconnection
    the index resumes where the elapsed time puts it, so index k always means time t0 + k / rate
    and the samples missed while the link was down count as lost.
    """

    def __init__(self, rate: float, samples_per_packet: int, gap_threshold: float = 0.25,
                 window: float = 5.0, max_slew: float = 0.0005, catch_up_slew: float = 0.02) -> None:
        self.samples_per_packet = samples_per_packet
        self.gap_threshold = gap_threshold
        self.clock = SampleClock(rate, window, max_slew, catch_up_slew)
        self.next_index = 0
        self.received = 0
        self.lost = 0
        self.gaps = 0
        self._new_session = True
        self._sequence: tuple | None = None
        self._expected_position = 0

    @property
    def rate(self) -> float:
        return self.clock.rate

    def new_session(self, rate: float | None = None, samples_per_packet: int | None = None,
                    sequence: tuple | None = None) -> None:
        """A new connection: the index goes on, the clock is re-anchored at the next arrival."""
        if rate is not None and rate != self.clock.rate:
            self.clock = self.clock.at_rate(rate)
        if samples_per_packet is not None:
            self.samples_per_packet = samples_per_packet
        self.clock.forget_arrivals()
        self._new_session = True
        self._sequence = sequence
        self._expected_position = 0

    def push(self, count: int, arrival: float, tag: int | None = None) -> tuple[int, int]:
        """Account for a packet of `count` samples; return (its first index, samples lost just before)."""
        missed = 0
        if self._sequence is not None and tag in self._sequence:
            position = self._sequence.index(tag)
            if not self._new_session:
                skipped = (position - self._expected_position) % len(self._sequence)
                missed = skipped * self.samples_per_packet
            self._expected_position = (position + 1) % len(self._sequence)
        clock = self.clock
        if self._new_session:
            self._new_session = False
            if clock.t0 is not None:
                # The stream restarted: the latest first index whose packet can have ended by now.
                predicted_end = (arrival - clock.t0) * clock.rate
                missed = max(0, math.floor(predicted_end - count) - self.next_index)
        else:
            late = arrival - clock.time_of(self.next_index + missed + count)
            if late > self.gap_threshold:
                period = len(self._sequence) if self._sequence else 1
                block = self.samples_per_packet * period
                missed += round(late * clock.rate / block) * block
        first = self.next_index + missed
        if missed:
            self.lost += missed
            self.gaps += 1
        self.next_index = first + count
        self.received += count
        clock.update(self.next_index, arrival)
        return first, missed

    def stamp(self, index: int) -> float:
        return self.clock.time_of(index)
