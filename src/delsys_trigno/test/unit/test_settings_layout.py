"""Node parameters and presets, checked by the shared validation; the column layout of what is published."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest
import yaml

from bento_common.validation import ConfigError
from delsys_trigno.client.settings import (
    DEFAULTS,
    SCHEMA,
    PublishOptions,
    StreamerConfig,
    from_params,
    read_file,
)
from delsys_trigno.config import preset_path
from delsys_trigno.layout import acc_columns, choose_sensors, emg_columns, imu_columns, session_columns

CONFIG = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config", "trigno.yaml")


def test_the_shipped_preset_is_the_home_of_every_default() -> None:
    assert os.path.samefile(preset_path("trigno.yaml"), CONFIG)
    with open(CONFIG) as handle:
        params = yaml.safe_load(handle)
    assert set(params) == set(SCHEMA["properties"])
    config, options = StreamerConfig(), PublishOptions()
    assert config.ports == {name: params[f"{name}_port"] for name in ("emg", "acc", "im_emg", "im_aux")}
    for key, value in params.items():
        for settings in (config, options):
            if hasattr(settings, key) and key != "sensors":
                assert getattr(settings, key) == value, key
    assert (config.max_slew, config.catch_up_slew) == (params["max_slew"], params["catch_up_slew"])
    assert options.sensors == tuple(params["sensors"])
    assert from_params(params) == (config, options)


def test_parameters_left_out_take_the_preset_value() -> None:
    config, options = from_params({"backoff_initial": 0.2, "emg_batch_size": 54})
    assert config.backoff_initial == 0.2 and options.emg_batch_size == 54
    assert config.max_slew == DEFAULTS["max_slew"] and config.gap_threshold == DEFAULTS["gap_threshold"]


def test_yaml_on_off_and_null_settings() -> None:
    config, _ = from_params({"imu": True, "upsample": None, "backwards_compatibility": False})
    assert config.imu == "on" and config.upsample is None and config.backwards_compatibility is False
    config, _ = from_params({"stall_timeout": 1})
    assert isinstance(config.stall_timeout, float)


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"emg_port": "fifty"}, "~emg_port: 'fifty' is not a TCP port number (1-65535)"),
        ({"command_port": 70000}, "~command_port: 70000 is not a TCP port number"),
        ({"sensors": [0, 3]}, "~sensors[0]: 0 is not a sensor number (1-16)"),
        ({"sensors": "1,2"}, "~sensors: must be a list, got '1,2'"),
        ({"emg_stream": "fast"}, "~emg_stream: 'fast' is not one of 'emg', 'im_emg', ''"),
        ({"imu": "sometimes"}, "~imu: 'sometimes' is not one of 'auto', 'on', 'off'"),
        ({"emg_batch_size": 0}, "~emg_batch_size: must be at least 1, got 0"),
        ({"emg_batch_size": 2.5}, "~emg_batch_size: must be an integer, got 2.5"),
        ({"stall_timeout": -1.0}, "~stall_timeout: must be above 0, got -1.0"),
        ({"max_slew": -0.1}, "~max_slew: must be at least 0, got -0.1"),
        ({"gap_threshold": float("nan")}, "~gap_threshold: must be a finite number, got nan"),
        ({"acc": "yes"}, "~acc: must be true or false, got 'yes'"),
        ({"host": ""}, "~host: must not be empty"),
        ({"max_slwe": 0.001}, "~max_slwe: unknown key"),
    ],
)
def test_wrong_parameters_are_named(params: dict, message: str) -> None:
    with pytest.raises(ConfigError, match=re.escape(message)):
        from_params(params, "/trigno")


def test_every_problem_is_listed_in_order_with_where_it_came_from(refusal) -> None:
    assert refusal(from_params, {"host": "", "acc": "yes", "realign_after": 0}, "/trigno").splitlines() == [
        "invalid trigno parameters /trigno:",
        "  ~host: must not be empty",
        "  ~acc: must be true or false, got 'yes'",
        "  ~realign_after: must be at least 1, got 0",
    ]


def test_a_wrong_preset_file_is_named(preset_problems) -> None:
    path, message = preset_problems("lab.yaml", "host: tcu\nlatency: -1\ncatch_up_slew: fast\n", read_file)
    assert message.splitlines() == [
        f"invalid trigno preset {path}:",
        "  latency: must be at least 0, got -1",
        "  catch_up_slew: must be a number, got 'fast'",
    ]
    path, message = preset_problems("lab.yaml", "host: [\n", read_file)
    assert re.search("(?s)" + re.escape(str(path)) + ".*not valid YAML", message)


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


def test_a_session_publishes_the_requested_or_every_paired_sensor() -> None:
    paired = {1: True, 2: True, 5: True, 9: False}
    modes = {1: 40, 2: 40, 5: 66}
    sensors, columns = session_columns((), paired, modes)
    assert sensors == [1, 2, 5]
    assert columns["emg"].sensor_ids == columns["im_emg"].sensor_ids == [1, 2, 5]
    assert columns["acc"].sensor_ids == [1] * 3 + [2] * 3 + [5] * 3
    assert columns["im_aux"].sensor_ids == [5] * 4
    sensors, columns = session_columns((2,), paired, modes)
    assert sensors == [2] and len(columns["im_aux"]) == 0
