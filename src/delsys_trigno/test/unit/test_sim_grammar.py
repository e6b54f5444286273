"""The emulator's command grammar and replies, and its signal sources (no sockets)."""

from __future__ import annotations

import numpy as np
import pytest

from delsys_trigno.emulator.sensors import sensors_from_config
from delsys_trigno.emulator.sim_signal import (
    COUNTER_EMG_STEP,
    CounterSignal,
    FileSignal,
    SyntheticSignal,
    counter_index,
    make_signal,
)
from delsys_trigno.emulator.trigno_sim import TrignoSim

SENSORS = [
    {"sensor": 1, "type": "D", "mode": 40},
    {"sensor": 5, "type": "L", "mode": 66},
    {"sensor": 6, "type": "L", "mode": 65},
]


@pytest.fixture()
def sim() -> TrignoSim:
    return TrignoSim(sensors=sensors_from_config(SENSORS))


@pytest.mark.parametrize(
    ("command", "reply"),
    [
        ("START", "OK"),
        ("STOP", "OK"),
        ("start", "OK"),
        ("FRAME INTERVAL?", "0.0135"),
        ("MAX SAMPLES EMG?", "27"),
        ("MAX SAMPLES AUX?", "2"),
        ("BACKWARDS COMPATIBILITY?", "YES"),
        ("UPSAMPLING?", "UPSAMPLING ON"),
        ("ENDIANNESS?", "LITTLE"),
        ("TRIGGER?", "TRIGGER START OFF STOP OFF"),
        ("TRIGGER START ON", "OK"),
        ("MASTER?", "YES"),
        ("MASTER", "NEW MASTER"),
        ("VERSION?", "3.6.0"),
        ("BASE SERIAL?", "BID: 000000"),
        ("SENSOR 1 PAIRED?", "YES"),
        ("SENSOR 2 PAIRED?", "NO"),
        ("SENSOR 1 TYPE?", "D"),
        ("SENSOR 5 TYPE?", "L"),
        ("SENSOR 5 MODE?", "66"),
        ("SENSOR 1 ACTIVE?", "YES"),
        ("SENSOR 1 CHANNEL 1 UNITS?", "V"),
        ("SENSOR 1 CHANNEL 1 RATE?", "2000"),
        ("SENSOR 1 CHANNEL 1 SAMPLES?", "27"),
        ("SENSOR 1 CHANNEL 2 UNITS?", "g"),
        ("SENSOR 6 CHANNEL 5 UNITS?", "deg/s"),
        ("SENSOR 6 CHANNEL 8 UNITS?", "uT"),
        ("SENSOR 6 AUXCHANNELCOUNT?", "9"),
        ("SENSOR 5 AUXCHANNELCOUNT?", "4"),
        ("SENSOR 1 CHANNEL 9 UNITS?", "INVALID COMMAND"),
        ("SENSOR 2 TYPE?", "CANNOT COMPLETE"),
        ("SENSOR 17 TYPE?", "INVALID COMMAND"),
        ("SENSOR 1 SETMODE 65", "SENSOR 1 SET TO MODE 65"),
        ("SENSOR 1 SETMODE 12345", "INVALID COMMAND"),
        ("SENSOR 1 FLY", "INVALID COMMAND"),
        ("UPSAMPLE MAYBE", "INVALID COMMAND"),
        ("", "INVALID COMMAND"),
    ],
)
def test_replies(sim: TrignoSim, command: str, reply: str) -> None:
    assert sim.respond(command) == reply


def test_settings_decide_the_emg_rate_and_are_refused_while_streaming(sim: TrignoSim) -> None:
    assert sim.respond("UPSAMPLE OFF") == "OK"
    assert sim.respond("BACKWARDS COMPATIBILITY OFF") == "OK"
    assert sim.respond("MAX SAMPLES EMG?") == "26"
    assert sim.respond("SENSOR 1 CHANNEL 1 RATE?").startswith("1925.925925")
    sim.streaming = True
    assert sim.respond("UPSAMPLE ON") == "CANNOT COMPLETE"
    assert sim.respond("SENSOR 1 SETMODE 40") == "CANNOT COMPLETE"


def test_unknown_modes_in_the_configuration_are_refused() -> None:
    with pytest.raises(ValueError, match="unknown mode"):
        sensors_from_config([{"sensor": 1, "mode": 999}])
    with pytest.raises(ValueError, match="out of"):
        sensors_from_config([{"sensor": 0}])


def test_synthetic_emg_follows_activation_within_range() -> None:
    source = SyntheticSignal(2000.0, {"activation": {1: 1.0}})
    rest = source.emg(4000)
    assert np.max(np.abs(rest)) <= 0.011
    rms = np.sqrt(np.mean(rest**2, axis=0))
    assert 1e-3 < rms[0] < 5e-3
    assert rms[1] < 2e-5
    source.set_activation({1: 0.0, 2: 0.5})
    later = source.emg(4000)
    rms = np.sqrt(np.mean(later[1000:] ** 2, axis=0))
    assert rms[0] < 2e-5 and rms[1] > 5e-4
    with pytest.raises(ValueError):
        source.set_activation({1: 1.5})
    with pytest.raises(ValueError):
        source.set_activation({17: 0.5})


def test_synthetic_emg_is_band_limited() -> None:
    source = SyntheticSignal(2000.0, {"activation": {1: 1.0}})
    x = source.emg(20000)[:, 0]
    spectrum = np.abs(np.fft.rfft(x)) ** 2
    freqs = np.fft.rfftfreq(len(x), 1 / 2000.0)
    inside = spectrum[(freqs > 30) & (freqs < 400)].mean()
    assert spectrum[freqs < 5].mean() < 0.05 * inside
    assert spectrum[freqs > 900].mean() < 0.05 * inside


def test_profile_steps_set_activation_over_time() -> None:
    config = {
        "profile": [{"at": 0.0, "levels": {3: 0.0}}, {"at": 1.0, "levels": {3: 1.0}}],
        "profile_period": 2.0,
    }
    source = SyntheticSignal(2000.0, config)
    assert source.activation(0.5)[2] == 0.0
    assert source.activation(1.5)[2] == 1.0
    assert source.activation(2.5)[2] == 0.0


def test_roll_profile_drives_orientation_acc_and_gyro() -> None:
    source = SyntheticSignal(2000.0, {"roll": {"sensors": [5], "amplitude_deg": 60.0, "period": 4.0}})
    t = np.linspace(0, 4, 200)
    block = source.aux(t)
    quat = block["quat"][:, 4]
    np.testing.assert_allclose(np.linalg.norm(quat, axis=1), 1.0, atol=1e-9)
    roll = 2 * np.arctan2(quat[:, 1], quat[:, 0])
    np.testing.assert_allclose(roll, np.radians(60) * np.sin(2 * np.pi * t / 4), atol=1e-9)
    acc = block["acc"][:, 4]
    np.testing.assert_allclose(np.arctan2(acc[:, 1], acc[:, 2]), roll, atol=0.05)
    assert np.max(np.abs(block["gyro"][:, 4, 0])) == pytest.approx(60 * 2 * np.pi / 4, rel=0.05)
    source.set_roll(5, 0.3)
    held = source.aux(t)["quat"][:, 4]
    np.testing.assert_allclose(2 * np.arctan2(held[:, 1], held[:, 0]), 0.3)


def test_counter_signal_encodes_the_sample_index() -> None:
    source = CounterSignal(2000.0)
    source.emg(10000)
    rows = source.emg(27)
    np.testing.assert_array_equal(counter_index(rows, COUNTER_EMG_STEP), (10000 + np.arange(27)) % 8192)
    assert np.max(np.abs(rows)) <= 0.011


def test_file_signal_replays_npz_and_csv(tmp_path) -> None:
    emg = np.random.default_rng(0).uniform(-0.005, 0.005, (100, 4))
    np.savez(tmp_path / "demo.npz", emg=emg)
    source = FileSignal(str(tmp_path / "demo.npz"), 2000.0)
    out = np.concatenate([source.emg(27) for _ in range(5)])
    np.testing.assert_allclose(out[:100, :4], emg)
    np.testing.assert_allclose(out[100:, :4], emg[:35])
    assert np.all(out[:, 4:] == 0)
    csv = tmp_path / "demo.csv"
    np.savetxt(csv, emg, delimiter=",", header="b1,b2,t1,t2", comments="")
    np.testing.assert_allclose(make_signal("file", 2000.0, path=str(csv)).emg(10)[:, :4], emg[:10])
    np.savez(tmp_path / "bad.npz", other=emg)
    with pytest.raises(ValueError, match="no 'emg'"):
        FileSignal(str(tmp_path / "bad.npz"), 2000.0)
    with pytest.raises(ValueError, match="unknown signal"):
        make_signal("noise", 2000.0)
