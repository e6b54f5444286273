"""GloveReader and GloveFeed against glove_sim through a real pseudo-terminal, with every fault."""

from __future__ import annotations

import math
import os

import pytest

from bento_common.ports.serial_lock import holder
from bento_common.waiting import Inbox, wait_for
from cyberglove.calibration import load_calibration
from cyberglove.emulator.glove_sim import GloveSim
from cyberglove.emulator.hand import HeldHand
from cyberglove.glove.feed import GloveFeed
from cyberglove.glove.protocol import GloveUnpluggedError, NoReplyError, ProtocolError, SampleError
from cyberglove.glove.reader import GloveReader, PortBusyError, ReaderSettings
from cyberglove.joints import GLOVE_18_JOINT_NAMES, joint_names
from cyberglove.sample import GLOVE_OK, NO_GLOVE, SAMPLE_ERROR, UNPLUGGED

CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config")
RANGES = {n: (0.0, 2.54) for n in joint_names(22)}  # 0.01 rad per sensor count


@pytest.fixture()
def sim():
    sims = []

    def make(sensors: int = 18) -> GloveSim:
        glove = GloveSim(sensors, HeldHand(joint_names(sensors)), RANGES).start()
        sims.append(glove)
        return glove

    yield make
    for glove in sims:
        glove.close()


@pytest.fixture()
def reader():
    readers = []

    def make(port: str, **kw) -> GloveReader:
        r = GloveReader(ReaderSettings(port, timeout=0.3, **kw))
        readers.append(r)
        return r

    yield make
    for r in readers:
        r.close()


@pytest.mark.parametrize("mode", ["poll", "stream"])
@pytest.mark.parametrize("sensors", [18, 22])
def test_reads_the_held_hand(sim, reader, mode: str, sensors: int) -> None:
    glove = sim(sensors)
    names = joint_names(sensors)
    glove.hand.set({names[0]: 0.0, names[1]: 1.27, names[-1]: 2.54})
    r = reader(glove.port, mode=mode, rate=100.0)
    info = r.open()
    assert info.sensors == sensors and info.wrist_toggle is True
    assert info.period == pytest.approx(0.01)
    assert glove.period == pytest.approx(0.01)  # the reader set it
    assert glove.status_enabled is True
    record = r.read()
    assert record.values[0] == 1 and record.values[1] == 128 and record.values[-1] == 254
    assert record.status == 0x04  # light on, button off
    assert glove.streaming is (mode == "stream")


def test_closing_stops_the_stream(sim, reader) -> None:
    glove = sim()
    r = reader(glove.port, mode="stream")
    r.open()
    r.read()
    r.close()
    wait_for(lambda: not glove.streaming, "the emulator to stop streaming")


@pytest.mark.parametrize("mode", ["poll", "stream"])
def test_sample_error_is_raised_and_reading_goes_on(sim, reader, mode: str) -> None:
    glove = sim()
    r = reader(glove.port, mode=mode)
    r.open()
    r.read()
    glove.inject("sample_error", 2)
    errors = 0
    for _ in range(10):  # a streamed record already in flight may precede the errors
        try:
            r.read()
        except SampleError:
            errors += 1
            continue
        if errors:
            break
    assert errors == 2
    assert r.read().values


@pytest.mark.parametrize("mode", ["poll", "stream"])
def test_unplugged_glove_raises(sim, reader, mode: str) -> None:
    glove = sim()
    r = reader(glove.port, mode=mode)
    r.open()
    glove.inject("unplugged")
    with pytest.raises(GloveUnpluggedError):
        for _ in range(10):
            r.read()


@pytest.mark.parametrize("mode", ["poll", "stream"])
def test_corrupt_record_is_detected_and_the_reader_resyncs(sim, reader, mode: str) -> None:
    glove = sim()
    r = reader(glove.port, mode=mode)
    r.open()
    glove.inject("corrupt", 1)
    with pytest.raises(ProtocolError):
        for _ in range(10):
            r.read()
    for _ in range(3):
        assert len(r.read().values) == 18


def test_silent_glove_is_no_reply(sim, reader) -> None:
    glove = sim()
    glove.inject("silent")
    r = reader(glove.port)
    with pytest.raises(NoReplyError):
        r.open()


def test_missing_port_is_an_os_error(reader) -> None:
    with pytest.raises(OSError):
        reader("/nonexistent/glove").open()


def test_feed_calibrates_and_reports_conditions(sim) -> None:
    glove = GloveSim(18, HeldHand(GLOVE_18_JOINT_NAMES), RANGES, link="")
    glove.hand.set({"G_WristPitch": 1.0})
    glove.start()
    calibration = load_calibration(os.path.join(CONFIG, "calibration", "glove_sim.cal"))
    samples, conditions = Inbox(), Inbox()
    feed = GloveFeed(ReaderSettings(glove.port, timeout=0.3), calibration, samples,
                     lambda c, t: conditions((c, t)))
    feed.start()
    try:
        conditions.wait_message(lambda c: c[0] == GLOVE_OK, "the glove reported ok")
        sample = samples.wait_count(1, "a sample")[0]
        assert len(sample.angles) == 18
        index = GLOVE_18_JOINT_NAMES.index("G_WristPitch")
        # 1.0 rad on a 0..2.54 rad sensor is byte 101; the emulated glove's calibration maps the
        # reading over its own range (-1.2..1.2 rad for the wrist): the angle is that, not 1.0.
        assert sample.raw[index] == pytest.approx(100 / 254)
        assert sample.angles[index] == pytest.approx(-1.2 + 2.4 * 100 / 254, abs=1e-5)  # 4-decimal degrees
        glove.inject("sample_error", 1)
        conditions.wait_message(lambda c: c[0] == SAMPLE_ERROR, "a sample error")
        mark = conditions.mark()
        glove.inject("unplugged")
        conditions.wait_message(lambda c: c[0] == UNPLUGGED, "unplugged", since=mark)
        glove.inject("none")
        conditions.wait_message(lambda c: c[0] == GLOVE_OK, "ok again", since=mark)
        glove.inject("silent")
        conditions.wait_message(lambda c: c[0] == NO_GLOVE, "a silent glove", since=mark)
        glove.inject("none")
        mark = conditions.mark()
        conditions.wait_message(lambda c: c[0] == GLOVE_OK, "ok after silence", since=mark)
        assert feed.counts["reconnects"] >= 1
        assert math.isfinite(samples.latest().angles[0])
    finally:
        feed.stop()
        glove.close()


def test_a_second_reader_on_the_port_of_a_running_one_is_refused_naming_the_holder(sim, reader):
    glove = sim()
    first = reader(glove.port)
    first.open()
    with pytest.raises(PortBusyError, match=rf"{glove.port} is in use by pid {os.getpid()} "):
        GloveReader(ReaderSettings(glove.port, timeout=0.3), holder=holder).open()
    with pytest.raises(PortBusyError, match=rf"{glove.port} is in use by another process: "):
        reader(glove.port).open()  # the stand-alone bridge server's reader names no process
    assert len(first.read().values) == 18  # the first reads on, undisturbed
    first.close()
    second = reader(glove.port)
    second.open()  # released with the first
    assert len(second.read().values) == 18


def test_a_second_feed_on_the_port_of_a_running_reader_reports_the_holder(sim, reader):
    glove = sim()
    first = reader(glove.port)
    first.open()
    calibration = load_calibration(os.path.join(CONFIG, "calibration", "glove_sim.cal"))
    samples, conditions = Inbox(), Inbox()
    feed = GloveFeed(ReaderSettings(glove.port, timeout=0.3), calibration, samples,
                     lambda c, t: conditions((c, t)), holder=holder)
    feed.start()
    try:
        condition = conditions.wait_message(lambda c: c[0] == NO_GLOVE, "the second feed refused")
        assert f"{glove.port} is in use by pid {os.getpid()} " in condition[1]
        assert len(first.read().values) == 18  # the first reads on, undisturbed
        first.close()
        conditions.wait_message(lambda c: c[0] == GLOVE_OK, "the feed took the released port")
    finally:
        feed.stop()
