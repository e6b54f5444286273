"""Node parameters and the column layout of what is published."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest
import yaml

from delsys_trigno.layout import acc_columns, choose_sensors, emg_columns, imu_columns
from delsys_trigno.settings import SettingsError, from_params

CONFIG = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config", "trigno.yaml")


def test_the_shipped_preset_is_valid_and_complete() -> None:
    with open(CONFIG) as handle:
        params = yaml.safe_load(handle)
    config, options = from_params(params)
    assert config.ports == {"emg": 50041, "acc": 50042, "im_emg": 50043, "im_aux": 50044}
    assert config.command_port == 50040
    assert options.emg_batch_size == 27 and options.aux_batch_size == 2
    assert options.sensors == ()
    known = {"command_port", *(f"{n}_port" for n in config.ports)} | set(vars(config)) | set(vars(options))
    assert set(params) <= known, set(params) - known


def test_yaml_on_off_and_null_settings() -> None:
    config, _ = from_params({"imu": True, "upsample": None, "backwards_compatibility": False})
    assert config.imu == "on" and config.upsample is None and config.backwards_compatibility is False


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"emg_port": "fifty"}, "~emg_port must be a TCP port"),
        ({"command_port": 70000}, "~command_port must be a TCP port"),
        ({"sensors": [0, 3]}, "~sensors must be a list"),
        ({"sensors": "1,2"}, "~sensors must be a list"),
        ({"emg_stream": "fast"}, "~emg_stream"),
        ({"imu": "sometimes"}, "~imu"),
        ({"emg_batch_size": 0}, "~emg_batch_size must be positive"),
        ({"emg_batch_size": 2.5}, "~emg_batch_size must be an integer"),
        ({"stall_timeout": -1.0}, "~stall_timeout must be positive"),
        ({"gap_threshold": float("nan")}, "~gap_threshold must be a number"),
        ({"acc": "yes"}, "~acc must be true or false"),
        ({"host": ""}, "~host"),
    ],
)
def test_wrong_parameters_are_named(params: dict, message: str) -> None:
    with pytest.raises(SettingsError, match=re.escape(message)):
        from_params(params)


def test_sensor_choice() -> None:
    paired = {1: True, 2: True, 5: True, 9: False}
    assert choose_sensors([], paired) == [1, 2, 5]
    assert choose_sensors([5, 1, 5], paired) == [1, 5]
    with pytest.raises(ValueError):
        choose_sensors([17], paired)


def test_columns_follow_the_port_layouts() -> None:
    rows = np.arange(2 * 144, dtype=np.float32).reshape(2, 144)
    emg = emg_columns([1, 5])
    np.testing.assert_array_equal(emg.take(rows[:, :16]), rows[:, [0, 4]])
    acc = acc_columns([2])
    assert acc.names == ["acc_x", "acc_y", "acc_z"] and acc.units == ["g"] * 3 and acc.sensor_ids == [2] * 3
    np.testing.assert_array_equal(acc.columns, [3, 4, 5])
    imu = imu_columns([1, 5, 6], {1: 40, 5: 66, 6: 65})
    assert imu.sensor_ids == [5] * 4 + [6] * 9
    assert imu.names[:4] == ["quat_w", "quat_x", "quat_y", "quat_z"]
    assert imu.names[4:] == [f"{q}_{a}" for q in ("acc", "gyro", "mag") for a in "xyz"]
    assert imu.units[4:] == ["g"] * 3 + ["deg/s"] * 3 + ["uT"] * 3
    np.testing.assert_array_equal(imu.columns[:4], [36, 37, 38, 39])
    np.testing.assert_array_equal(imu.columns[4:], np.arange(45, 54))
