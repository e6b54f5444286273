"""The emulator checked by a client its authors did not write: pyomyo (PyPI), in raw EMG mode.

pyomyo is used as published. Its own API takes the serial device, which bypasses its
auto-detection (a pseudo-terminal has no USB ids). It blocks without timeouts, so it runs in a
daemon thread and the test waits, with a deadline, for what it delivers.
"""

from __future__ import annotations

import threading

import pytest
import serial

from bento_common.waiting import Inbox
from myo_ros.emulator.signals import counter_index

pyomyo = pytest.importorskip("pyomyo")


def run_pyomyo(device: str, mode, stop: threading.Event, **handlers) -> None:
    """pyomyo's own loop; it ends when the test stops it or the emulator goes away under it."""
    myo = pyomyo.Myo(device, mode=mode)
    for kind, handler in handlers.items():
        getattr(myo, f"add_{kind}_handler")(handler)
    try:
        myo.connect()
        while not stop.is_set():
            myo.run()
        myo.disconnect()
    except (OSError, serial.SerialException):
        pass


@pytest.fixture
def pyomyo_on(make_sim):
    stop = threading.Event()

    def start(mode, **sim_options):
        sim = make_sim(**sim_options)
        emg, imu = Inbox(), Inbox()
        handlers = {"emg": lambda values, moving: emg.put((tuple(values), moving)),
                    "imu": lambda quat, acc, gyro: imu.put((quat, acc, gyro))}
        threading.Thread(target=run_pyomyo, args=(sim.device, mode, stop), kwargs=handlers,
                         daemon=True).start()
        return sim, emg, imu

    yield start
    stop.set()


def test_pyomyo_reads_raw_emg_at_two_samples_per_notification(pyomyo_on):
    sim, emg, imu = pyomyo_on(pyomyo.emg_mode.RAW)
    samples = emg.wait_count(400, "400 raw EMG samples in pyomyo")
    indices = [counter_index(values) for values, _ in samples]
    assert indices == list(range(indices[0], indices[0] + 400))
    assert all(-128 <= v <= 127 for values, _ in samples for v in values)
    assert sim.model.emg_mode == 3 and sim.model.sleep_mode == 1
    (quat, acc, _), *_ = imu.wait_count(5, "IMU in pyomyo")
    assert quat == (16384, 0, 0, 0) and acc == (0, 0, 2048)  # raw units, w first on the wire


def test_pyomyo_reads_the_preprocessed_stream(pyomyo_on):
    sim, emg, _ = pyomyo_on(pyomyo.emg_mode.PREPROCESSED)
    samples = emg.wait_count(20, "20 preprocessed samples in pyomyo")
    values = [v[0] + 1024 * v[1] for v, _ in samples]
    assert values == list(range(values[0], values[0] + 20))
    assert sim.model.emg_mode == 1


def test_pyomyo_decodes_the_six_byte_classifier_payload(make_sim):
    # pyomyo turns the classifier on only in its filtered mode (set-mode 01 03 02 01 01).
    sim = make_sim(classifier_bytes=6, sync_delay=0.05, pose_period=0.1)
    stop = threading.Event()
    arm, poses = Inbox(), Inbox()
    handlers = {"arm": lambda a, x: arm.put((a, x)), "pose": poses.put}
    threading.Thread(target=run_pyomyo, args=(sim.device, pyomyo.emg_mode.FILTERED, stop), kwargs=handlers,
                     daemon=True).start()
    try:
        right_arm = (pyomyo.Arm.RIGHT, pyomyo.XDirection.X_TOWARD_WRIST)
        assert arm.wait_count(1, "arm sync in pyomyo") == [right_arm]
        assert poses.wait_count(2, "two poses in pyomyo") == [pyomyo.Pose.FIST, pyomyo.Pose.WAVE_IN]
    finally:
        stop.set()
