"""The emulator's own codec and armband model, byte for byte against the reference."""

from __future__ import annotations

import os
import struct

import numpy as np
import pytest

from myo_ros.emulator import bgapi_codec as codec
from myo_ros.emulator.dongle_sim import DongleSim
from myo_ros.emulator.myo_model import MyoModel, WriteRefusedError
from myo_ros.emulator.signals import (
    CounterSource,
    SyntheticSource,
    counter_emg,
    counter_index,
    load_emg_file,
    make_source,
)

REAL_SCAN_RESPONSE = bytes.fromhex(
    "80 2a 06 00 c7 00 12 c4 16 9a 3a fa 00 ff 1f 09 08 4d 79 6f 00 00 00 00 00"
    " 02 01 06 11 06 42 48 12 4a 7f 2c 48 47 b9 de 04 a9 01 00 06 d5")


def test_the_advertisement_is_the_real_scan_response_byte_for_byte():
    model = MyoModel()
    sender = bytes.fromhex("12c4169a3afa")
    assert codec.scan_response_event(-57, sender, model.advertising_data()) == REAL_SCAN_RESPONSE


def test_host_commands_are_read_across_chunks_and_garbage_is_skipped():
    reader = codec.CommandReader()
    stream = b"\xff\x80" + bytes([0, 1, 3, 0, 2]) + bytes([0, 3, 4, 4, 0, 0x17, 0])
    commands = []
    for byte in stream:
        commands += reader.feed(bytes([byte]))
    assert [(c.cls, c.cmd, c.payload) for c in commands] == [(3, 0, b"\x02"), (4, 4, b"\x00\x17\x00")]
    assert reader.skipped == 2


def test_events_have_the_layouts_the_reference_gives():
    status = codec.connection_status_event(0, 5, bytes(6), 6, 64, 0)
    assert status[:4] == bytes([0x80, 16, 3, 0]) and len(status) == 20
    value = codec.attribute_value_event(0, 0x17, 0, struct.pack("<4H", 1, 5, 1970, 2))
    assert len(value) - 4 == 13  # myo-raw unpacks exactly 13 bytes: 'BHBBHHHH'
    assert codec.procedure_completed_event(0, 0, 0x19) == bytes([0x80, 5, 4, 1, 0, 0, 0, 0x19, 0])


def test_writes_switch_subscriptions_and_modes():
    m = MyoModel()
    m.write(0x2C, b"\x01\x00")
    m.write(0x24, b"\x02\x00")
    m.write(0x12, b"\x01\x10")  # what pyomyo writes to the battery CCCD
    m.write(0x19, bytes([1, 3, 3, 1, 1]))
    assert m.subscribed(0x2B) and m.subscriptions[0x23] == 2 and m.subscribed(0x11)
    assert (m.emg_mode, m.imu_mode, m.classifier_mode) == (3, 1, 1)
    assert not m.raw_emg_streaming()  # three EMG characteristics are not subscribed yet
    for cccd in (0x2F, 0x32, 0x35):
        m.write(cccd, b"\x01\x00")
    assert m.raw_emg_streaming()
    m.write(0x19, bytes([9, 1, 1]))
    m.write(0x19, bytes([3, 1, 3]))
    assert m.sleep_mode == 1 and m.vibrations == [3]


@pytest.mark.parametrize("handle,value", [(0x19, bytes([1, 3, 3])), (0x19, bytes([0x42, 0])),
                                          (0x17, b"\x00"), (0x1D, b"\x01")])
def test_wrong_writes_are_refused_with_an_att_error(handle, value):
    with pytest.raises(WriteRefusedError):
        MyoModel().write(handle, value)


def test_legacy_firmware_streams_after_its_parameters():
    m = MyoModel(firmware=(0, 9, 0, 1))
    m.write(0x28, b"\x01\x00")
    m.write(0x1D, b"\x01\x00")
    assert not m.hidden_emg_streaming()
    m.write(0x19, struct.pack("<BBBBHBBBBB", 2, 9, 2, 1, 1000, 100, 20, 50, 0, 0))
    assert m.hidden_emg_streaming() and m.imu_streaming()


def test_counter_signal_names_its_index():
    for index in (0, 1, 255, 256, 65535, 70000, 16_000_000):
        pods = counter_emg(index)
        assert all(-128 <= v <= 127 for v in pods) and counter_index(pods) == index


def test_synthetic_emg_contracts_biceps_and_triceps_in_turn():
    source = SyntheticSource(period=4.0)
    biceps = np.array([source.emg(k) for k in range(0, 400)])  # first half period: biceps (pod 3)
    triceps = np.array([source.emg(k) for k in range(400, 800)])
    assert np.abs(biceps[:, 2]).mean() > 4 * np.abs(biceps[:, 7]).mean()
    assert np.abs(triceps[:, 7]).mean() > 4 * np.abs(triceps[:, 2]).mean()
    assert CounterSource().imu(5)[7] == 5


def test_file_signals_are_checked(tmp_path):
    good = tmp_path / "emg.csv"
    np.savetxt(good, np.tile(np.arange(8) - 4, (10, 1)), delimiter=",")
    assert load_emg_file(str(good)).shape == (10, 8)
    assert make_source("file", str(good)).emg(12) == list(range(-4, 4))
    bad = tmp_path / "bad.npy"
    np.save(bad, np.zeros((5, 7)))
    with pytest.raises(ValueError, match=r"\(n, 8\)"):
        load_emg_file(str(bad))
    with pytest.raises(ValueError, match="does not exist"):
        load_emg_file(os.path.join(str(tmp_path), "missing.csv"))
    with pytest.raises(ValueError, match="needs a file"):
        make_source("file")


def test_unknown_commands_get_an_error_response_not_silence():
    sim = DongleSim(CounterSource()).start()
    fd = os.open(sim.device, os.O_RDWR | os.O_NOCTTY)
    try:
        os.write(fd, bytes([0, 0, 0, 1]))  # system_hello: not emulated
        reply = b""
        while len(reply) < 6:
            reply += os.read(fd, 64)
        assert reply == codec.result_response(0, 1, codec.UNKNOWN_COMMAND)
    finally:
        os.close(fd)
        sim.stop()
    with pytest.raises(ValueError, match="fault must be one of"):
        sim.inject("meltdown")
