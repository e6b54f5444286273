"""The client against the emulated dongle and armband, through a real pseudo-terminal.

The emulator's counter signal makes every EMG sample name its own index, so each test checks
that what arrived is exactly what was sent, in order, under the index the client gave it.
"""

from __future__ import annotations

import os
import time
import types

import pytest

from bento_common.diagnostics import ERROR, OK, WARN
from bento_common.ports.serial_lock import PortInUseError
from bento_common.waiting import wait_for
from myo_ros.client import myohw
from myo_ros.client.dongle import Dongle, DongleTimeoutError
from myo_ros.client.myo import MyoLink, Timeouts
from myo_ros.emulator.myo_model import MyoModel
from myo_ros.emulator.signals import counter_imu_index, counter_index


def consecutive(samples):
    """The client's indices and the emulator's counter move together, one per sample."""
    offset = counter_index(samples[0][1]) - samples[0][0]
    return all(counter_index(pods) - index == offset for index, pods, _ in samples)


@pytest.mark.parametrize("mode", ["raw", "filtered"])
def test_raw_and_filtered_emg_arrive_at_200_hz_two_samples_per_notification(make_sim, make_session,
                                                                             streaming, mode):
    sim = make_sim()
    session, rec = make_session(sim.device, mode)
    streaming(rec)
    samples = rec.emg.wait_count(400, "400 EMG samples")
    assert consecutive(samples)
    assert [s[0] for s in samples] == list(range(samples[0][0], samples[0][0] + 400))
    stamps = [s[2] for s in samples]
    # Spaced by the sample clock: the anchor moves at most catch_up_slew (0.02 s/s) per notification.
    slack = 0.02 * 2 / 200.0 + 1e-6
    assert all(b - a == pytest.approx(1 / 200.0, abs=slack) for a, b in zip(stamps, stamps[1:]))
    assert stamps[0::2][1] - stamps[0] == pytest.approx(2 / 200.0, abs=slack)
    assert sim.model.emg_mode == myohw.EMG_MODES[mode]
    assert session.emg.lost == 0


def test_preprocessed_emg_arrives_at_50_hz_on_the_hidden_characteristic(make_sim, make_session, streaming):
    sim = make_sim()
    _, rec = make_session(sim.device, "preprocessed")
    streaming(rec)
    samples = rec.emg.wait_count(60, "60 preprocessed samples")
    values = [s[1][0] + 1024 * s[1][1] for s in samples]
    assert values == list(range(values[0], values[0] + 60))
    assert samples[1][2] - samples[0][2] == pytest.approx(1 / 50.0, abs=0.02 / 50.0 + 1e-6)
    assert sim.model.emg_mode == 1 and sim.model.subscribed(0x27) and not sim.model.subscribed(0x2B)


def test_imu_arrives_in_order_with_its_own_clock(make_sim, make_session, streaming):
    sim = make_sim()
    _, rec = make_session(sim.device)
    streaming(rec)
    imu = rec.imu.wait_count(60, "60 IMU samples")
    raw = [round(s.angular_velocity[0] * 180 / 3.141592653589793 * 16) for _, s, _ in imu]
    raw_y = [round(s.angular_velocity[1] * 180 / 3.141592653589793 * 16) for _, s, _ in imu]
    indices = [counter_imu_index((x, y)) for x, y in zip(raw, raw_y)]
    assert indices == list(range(indices[0], indices[0] + 60))
    assert imu[0][1].orientation == (0.0, 0.0, 0.0, 1.0)  # identity: w last
    assert imu[1][2] - imu[0][2] == pytest.approx(1 / 50.0, abs=0.02 / 50.0 + 1e-6)


def test_the_sequence_enables_everything_and_keeps_the_armband_awake(make_sim, make_session, streaming):
    sim = make_sim()
    session, rec = make_session(sim.device)
    streaming(rec)
    m = sim.model
    assert m.sleep_mode == 1
    assert all(m.subscribed(h) for h in (0x1C, 0x23, 0x2B, 0x2E, 0x31, 0x34, 0x11))
    assert m.subscriptions[0x23] == 2  # indications
    assert session.connection.firmware == myohw.Firmware(1, 5, 1970, 2)
    assert session.connection.rssi == -57 and session.connection.name == "Myo"
    assert session.battery == 87


def test_the_arm_sync_and_poses_decode_from_six_and_three_bytes(make_sim, make_session, streaming):
    for size in (6, 3):
        sim = make_sim(classifier_bytes=size, sync_delay=0.05, pose_period=0.1)
        session, rec = make_session(sim.device)
        streaming(rec)
        events = rec.classifier.wait_count(3, f"arm sync and two poses ({size}-byte payloads)")
        assert (events[0].kind, events[0].arm, events[0].xdir) == (myohw.ARM_SYNCED, 1, 1)
        assert [e.pose for e in events[1:]] == [1, 2]
        assert session.bad_values == 0
        session.stop()
        sim.stop()


def test_a_given_address_skips_the_scan_and_a_wrong_one_times_out(make_sim, make_session, streaming):
    sim = make_sim(address="E4:1C:0B:5D:27:C8")
    session, rec = make_session(sim.device, mac="E4:1C:0B:5D:27:C8")
    streaming(rec)
    assert session.connection.rssi is None and session.connection.address == "E4:1C:0B:5D:27:C8"
    session.stop()
    _, rec = make_session(sim.device, mac="E4:1C:0B:5D:27:C9", timeouts=Timeouts(connect=0.3))
    state = rec.states.wait_message(lambda s: s[0] == "error", "an error for the absent address")
    assert "connection status" in state[1]


def test_old_firmware_takes_the_legacy_path_and_streams_preprocessed(make_sim, make_session, streaming):
    sim = make_sim(model=MyoModel(firmware=(0, 9, 0, 1)))
    session, rec = make_session(sim.device, "raw")
    streaming(rec)
    assert session.connection.emg_mode == "preprocessed"
    rec.emg.wait_count(20, "20 preprocessed samples from old firmware")
    rec.imu.wait_count(20, "20 IMU samples from old firmware")
    assert (0x19, bytes([2, 9, 2, 1, 0xE8, 0x03, 100, 20, 50, 0, 0])) in sim.model.writes


def test_a_silent_dongle_is_a_clear_error_within_the_timeout(make_sim):
    sim = make_sim()
    sim.inject("silent", 30.0)
    dongle = Dongle(sim.device)
    dongle.open()
    link = MyoLink(dongle, listener=None, timeouts=Timeouts(command=0.3))
    started = time.monotonic()
    with pytest.raises(DongleTimeoutError, match="no response"):
        link.connect("raw")
    assert time.monotonic() - started < 15.0  # the command timeout answered, not the 30 s silence's end
    dongle.close()


def test_silence_while_streaming_is_an_error_then_the_session_recovers(make_sim, make_session, streaming):
    sim = make_sim()
    session, rec = make_session(sim.device, timeouts=Timeouts(command=0.3), stall_timeout=0.5,
                                backoff_initial=0.1, backoff_max=0.2)
    streaming(rec)
    rec.emg.wait_count(100, "EMG before the silence")
    mark = rec.states.mark()
    sim.inject("silent", 2.0)
    rec.states.wait_message(lambda s: s[0] == "disconnected" and "no data" in s[1], "the stall noticed",
                            since=mark)
    error = rec.states.wait_message(lambda s: s[0] == "error", "the silent dongle's error", since=mark)
    assert "does not answer" in error[1]
    (status,) = session.statuses("myo")
    assert status.level == ERROR and "does not answer" in status.message
    streaming(rec, since=mark)
    after = rec.emg.mark()
    rec.emg.wait_count(100, "EMG after recovery", since=after)
    session.statuses("myo")  # rates from here on
    rec.emg.wait_count(300, "more EMG after recovery", since=after)
    assert session.statuses("myo")[0].level == OK
    # The silence lost samples; the index says how many, and what arrived is still consistent.
    assert session.emg.lost > 0
    assert consecutive(rec.emg.items(after))


def test_a_dropped_link_reconnects_and_the_index_goes_on(make_sim, make_session, streaming):
    sim = make_sim()
    session, rec = make_session(sim.device, backoff_initial=0.1)
    streaming(rec)
    rec.emg.wait_count(50, "EMG before the drop")
    mark = rec.states.mark()
    assert sim.inject("disconnect") == "link dropped"
    rec.states.wait_message(lambda s: s[0] == "disconnected" and "dropped" in s[1], "the drop noticed",
                            since=mark)
    streaming(rec, since=mark)
    before = rec.emg.mark()
    rec.emg.wait_count(50, "EMG after reconnecting", since=before)
    indices = [s[0] for s in rec.emg.items()]
    assert indices == sorted(indices) and len(set(indices)) == len(indices)
    assert session.connects == 2


def test_an_unplugged_dongle_is_noticed_and_a_new_one_is_used(make_sim, make_session, streaming):
    first = make_sim()
    ports = [first.device]
    _, rec = make_session(lambda: ports[-1], backoff_initial=0.1, backoff_max=0.2)
    streaming(rec)
    mark = rec.states.mark()
    first.stop()
    rec.states.wait_message(lambda s: s[0] in ("disconnected", "error"), "the unplugged dongle noticed",
                            since=mark)
    second = make_sim()
    ports.append(second.device)
    streaming(rec, since=mark)
    rec.emg.wait_count(20, "EMG from the new dongle", since=rec.emg.mark())


def test_garbage_on_the_line_loses_no_correct_sample(make_sim, make_session, streaming):
    sim = make_sim()
    session, rec = make_session(sim.device)
    streaming(rec)
    sim.inject("garbage_rate", 0.2)
    mark = rec.emg.mark()
    rec.emg.wait_count(600, "EMG through the garbage", since=mark)
    sim.inject("garbage_rate", 0.0)
    wait_for(lambda: session._dongle.framer.skipped_bytes > 0, "skipped garbage bytes")
    # Garbage can hide a packet (no checksum) but never alters one: every sample is where its index says.
    assert consecutive(rec.emg.items(mark))


def test_vibrate_and_leds_reach_the_armband(make_sim, make_session, streaming):
    sim = make_sim()
    session, rec = make_session(sim.device)
    streaming(rec)
    session.vibrate(2)
    session.link.set_leds((255, 0, 0), (0, 0, 255))
    assert sim.model.vibrations == [2]
    assert sim.model.leds == (255, 0, 0, 0, 0, 255)
    with pytest.raises(ValueError):
        session.vibrate(7)


def test_diagnostics_report_rates_battery_rssi_and_firmware(make_sim, make_session, streaming):
    sim = make_sim()
    session, rec = make_session(sim.device)
    streaming(rec)
    session.statuses("myo")
    rec.emg.wait_count(len(rec.emg) + 200, "another second of EMG")
    (status,) = session.statuses("myo")
    values = dict(status.values)
    assert status.level == OK and status.hardware_id == "FA:3A:9A:16:C4:12"
    assert float(values["EMG rate [Hz]"]) == pytest.approx(200, rel=0.2)
    assert values["firmware"] == "1.5.1970.2" and values["RSSI [dBm]"] == "-57"
    assert values["battery [%]"] == "87" and values["lost EMG samples"] == "0"


def test_an_imu_sample_of_impossible_orientation_is_rejected_counted_and_reported(make_sim, make_session,
                                                                                  streaming):
    sim = make_sim()
    session, rec = make_session(sim.device)
    streaming(rec)
    session.statuses("myo")
    first = rec.imu.wait_count(5, "IMU before the fault")[-1][0]
    sim.inject("imu_out_of_range", 3)
    after = rec.imu.wait_message(lambda s: s[0] > first + 10, "IMU after the fault")
    imu = [s for s in rec.imu.items() if s[0] <= after[0]]
    indices = [index for index, _, _ in imu]
    # The counter signal's orientation is the identity: none of the three norm-4 samples came through,
    # and their indices are missing from the published stream.
    assert all(sample.orientation == (0.0, 0.0, 0.0, 1.0) for _, sample, _ in imu)
    assert len(set(range(indices[0], indices[-1] + 1)) - set(indices)) == 3
    (status,) = session.statuses("myo")
    assert status.level == WARN
    assert status.message == "3 IMU samples out of range rejected (orientation quaternion of norm 4, not 1)"
    assert dict(status.values)["IMU samples out of range"] == "3"
    assert session.imu_counter.lost == 0 and session.bad_values == 0


def test_a_second_client_on_the_dongle_of_a_running_one_is_refused_naming_the_holder(make_sim):
    sim = make_sim()
    first = Dongle(sim.device)
    first.open()
    try:
        second = Dongle(sim.device)
        with pytest.raises(PortInUseError, match=rf"{sim.device} is in use by pid {os.getpid()} "):
            second.open()
        assert first.alive
        batteries = []
        listener = types.SimpleNamespace(on_battery=lambda level, stamp: batteries.append(level))
        MyoLink(first, listener=listener, timeouts=Timeouts(command=2.0)).connect("raw")
        assert len(batteries) == 1  # the first still connects through the dongle, to the battery read
        second.close()  # a refused client's close leaves the first's lock alone
        with pytest.raises(PortInUseError):
            Dongle(sim.device).open()
    finally:
        first.close()
    third = Dongle(sim.device)
    third.open()  # released with the first
    third.close()


def test_a_second_session_on_a_streaming_dongle_reports_the_holder_and_takes_over_when_free(
        make_sim, make_session, streaming):
    sim = make_sim()
    first, first_rec = make_session(sim.device)
    streaming(first_rec)
    _, second_rec = make_session(sim.device, backoff_initial=0.1, backoff_max=0.2)
    _, detail = second_rec.states.wait_message(lambda s: s[0] == "error", "the second session refused")
    assert f"{sim.device} is in use by pid {os.getpid()} " in detail
    first_rec.emg.wait_count(200, "the first session's EMG after the refusal", since=first_rec.emg.mark())
    assert first.connects == 1
    first.stop()
    streaming(second_rec, since=second_rec.states.mark())  # the dongle is free: the second connects
