"""Reload with rollback: a new configuration runs whole, or the old one keeps running."""

from __future__ import annotations

import os

import pytest
import yaml

from bento_common.waiting import wait_for
from bento_controller.config import load_arm_config
from bento_controller.driver.arm_driver import ArmDriver
from bento_controller.driver.commands import POSITION
from bento_controller.emulator.dynamixel_sim import DynamixelSim
from bento_controller.units import rad_to_ticks

BENTO = os.path.join(os.path.dirname(__file__), "..", "..", "config", "bento_arm.yaml")


def data() -> dict:
    with open(BENTO) as stream:
        return yaml.safe_load(stream)


@pytest.fixture
def running(tmp_path):
    link = str(tmp_path / "ttyBENTO")
    sim = DynamixelSim.from_arm_config(BENTO, link=link, return_delay_us=0)
    sim.start()
    driver = ArmDriver(load_arm_config(data()).with_port(link), connect_timeout=5.0)
    yield sim, driver
    driver.stop()
    sim.stop()


def test_new_limits_apply_on_the_running_bus(running) -> None:
    sim, driver = running
    bus = driver.bus
    narrower = data()
    narrower["joints"][4]["max"] = 2400
    ok, message = driver.reload(load_arm_config(narrower).with_port(driver.arm.bus.port))
    assert ok, message
    assert driver.bus is bus and driver.arm.joint("hand").max == 2400
    driver.bus.submit(["hand"], [POSITION], [3.0], [])
    wait_for(lambda: sim.bus.servo(5).goal_position == 2400, "the hand's goal at the new limit")


def test_a_bus_that_does_not_start_rolls_back_to_the_old_configuration(running, tmp_path) -> None:
    sim, driver = running
    old_arm = driver.arm
    elsewhere = load_arm_config(data()).with_port(str(tmp_path / "no_such_port"))
    driver.connect_timeout = 0.3
    ok, message = driver.reload(elsewhere)
    assert not ok and "cannot open" in message
    assert driver.arm == old_arm
    # The old bus is back: it takes commands on the old port.
    driver.bus.submit(["elbow_flexion"], [POSITION], [0.2], [])
    wait_for(lambda: sim.bus.servo(2).goal_position == rad_to_ticks(0.2),
             "the elbow command after the rollback")


def test_a_new_servo_list_restarts_the_bus(running) -> None:
    sim, driver = running
    bus = driver.bus
    fewer = data()
    fewer["joints"] = fewer["joints"][:3]
    ok, message = driver.reload(load_arm_config(fewer).with_port(driver.arm.bus.port))
    assert ok, message
    assert driver.bus is not bus
    assert driver.arm.names == ["shoulder_rotation", "elbow_flexion", "wrist_rotation"]
    driver.bus.submit(["wrist_rotation"], [POSITION], [0.3], [])
    wait_for(lambda: sim.bus.servo(3).goal_position == rad_to_ticks(0.3), "the wrist command on the new bus")
