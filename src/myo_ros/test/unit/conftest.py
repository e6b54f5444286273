"""Fixtures: emulated dongles on ptys and client sessions that record what they deliver.

Both are stopped after each test, whatever the test did.
"""

from __future__ import annotations

import pytest

from bento_common.waiting import Inbox
from myo_ros.client.session import MyoSession, SessionConfig
from myo_ros.emulator.dongle_sim import DongleSim
from myo_ros.emulator.signals import make_source


class Recorder:
    """The session's sink: every EMG sample as (index, pods, stamp), IMU, classifier, states."""

    def __init__(self) -> None:
        self.emg = Inbox()
        self.imu = Inbox()
        self.classifier = Inbox()
        self.states = Inbox()

    def emg_sink(self, first_index, samples, stamps, moving):
        for i, (pods, stamp) in enumerate(zip(samples, stamps)):
            self.emg.put((first_index + i, tuple(pods), stamp))

    def imu_sink(self, index, sample, stamp):
        self.imu.put((index, sample, stamp))

    def classifier_sink(self, event, stamp):
        self.classifier.put(event)

    def state_sink(self, state, detail):
        self.states.put((state, detail))


class SinkAdapter:
    def __init__(self, recorder: Recorder) -> None:
        self.emg = recorder.emg_sink
        self.imu = recorder.imu_sink
        self.classifier = recorder.classifier_sink
        self.state = recorder.state_sink


def wait_streaming(recorder: Recorder, since: int = 0, timeout: float = 20.0):
    return recorder.states.wait_message(lambda s: s[0] == "streaming", "the session streaming",
                                        timeout, since)


@pytest.fixture
def make_sim():
    sims = []

    def make(signal: str = "counter", **options) -> DongleSim:
        sim = DongleSim(make_source(signal), **options).start()
        sims.append(sim)
        return sim

    yield make
    for sim in sims:
        sim.stop()


@pytest.fixture
def make_session():
    sessions = []

    def make(port_source, emg_mode: str = "raw", **config) -> tuple[MyoSession, Recorder]:
        recorder = Recorder()
        source = port_source if callable(port_source) else (lambda: port_source)
        session = MyoSession(SessionConfig(emg_mode=emg_mode, **config), SinkAdapter(recorder), source)
        sessions.append(session)
        session.start()
        return session, recorder

    yield make
    for session in sessions:
        session.stop()


@pytest.fixture
def streaming():
    return wait_streaming
