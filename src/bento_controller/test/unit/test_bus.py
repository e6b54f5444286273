"""The bus owner driven through the real dynamixel_sdk against the pty servo-bus emulator."""

from __future__ import annotations

import inspect
import os

import dynamixel_sdk
import pytest
import yaml

from bento_common.errors import StartupError
from bento_common.waiting import wait_for
from bento_controller import control_table as ct
from bento_controller.config import load_arm_config
from bento_controller.control_table import RAD_PER_TICK
from bento_controller.driver.bus import ServoBusDriver
from bento_controller.driver.commands import POSITION, POSITION_VELOCITY, VELOCITY, CommandRejectedError
from bento_controller.driver.cycle_timing import PublishSchedule, StallMeter
from bento_controller.driver.servo_link import wire_limit
from bento_controller.emulator.dynamixel_sim import DynamixelSim
from bento_controller.units import rad_to_ticks

CONFIG_DIR = os.path.join(os.path.dirname(__file__), "..", "..", "config")
BENTO = os.path.join(CONFIG_DIR, "bento_arm.yaml")
MX2 = os.path.join(CONFIG_DIR, "mx2_arm.yaml")


def _data(path: str) -> dict:
    with open(path) as stream:
        return yaml.safe_load(stream)


@pytest.fixture
def rig(tmp_path):
    """rig(config) -> (sim, bus): an emulator on a pty link and a connected, running ServoBusDriver."""
    made = []

    def make(config=BENTO, sim_config=None, return_delay_us=0, start=True, **bus_overrides):
        data = _data(config) if isinstance(config, str) else config
        data = dict(data, bus=dict(data["bus"], **bus_overrides))
        link = str(tmp_path / f"ttyBENTO{len(made)}")
        sim = DynamixelSim.from_arm_config(sim_config or data, link=link, return_delay_us=return_delay_us)
        sim.start()
        arm = load_arm_config(data).with_port(link)
        bus = ServoBusDriver(arm)
        made.append((sim, bus))
        if start:
            bus.connect(timeout=5.0)
            bus.start()
        return sim, bus

    yield make
    for sim, bus in made:
        bus.stop(shutdown="hold")
        sim.stop()


def _servo(bus: ServoBusDriver, name: str):
    return bus.snapshot().servos[bus.arm.names.index(name)]


@pytest.mark.parametrize("config", [BENTO, MX2])
def test_reads_every_servo_with_its_model(rig, config: str) -> None:
    sim, bus = rig(config)
    assert wait_for(lambda: bus.snapshot().cycles > 20, "bus.snapshot().cycles > 20")
    snap = bus.snapshot()
    for servo, joint in zip(snap.servos, bus.arm.joints):
        assert not servo.stale and servo.comm_errors == 0
        assert servo.model_number == ct.get_table(joint.model, bus.protocol).model_number
        assert servo.position == sim.bus.servo(joint.id).present_position
        assert servo.torque_enabled and sim.bus.servo(joint.id).torque_enabled
        assert 11.0 < servo.voltage < 13.0
    assert snap.loop_rate > 0.0


@pytest.mark.parametrize("config", [BENTO, MX2])
def test_position_command_reaches_the_target(rig, config: str) -> None:
    sim, bus = rig(config)
    bus.submit(["elbow_flexion", "hand"], [POSITION, POSITION_VELOCITY], [0.3, 0.5], [0.0, 1.5])
    goal_elbow, goal_hand = rad_to_ticks(0.3), rad_to_ticks(0.5)
    assert wait_for(lambda: abs(sim.bus.servo(2).present_position - goal_elbow) <= 2
                    and abs(sim.bus.servo(5).present_position - goal_hand) <= 2,
                    "abs(sim.bus.servo(2).present_position - goal_elbow) <= 2 and abs(si...")
    assert wait_for(lambda: _servo(bus, "elbow_flexion").reached and _servo(bus, "hand").reached,
                    "_servo(bus, 'elbow_flexion').reached and _servo(bus, 'hand').reached")
    assert sim.bus.servo(2).goal_speed == round(0.54 / (bus.speed_unit))


def test_velocity_runs_in_its_direction_then_watchdog_holds(rig) -> None:
    sim, bus = rig(BENTO, watchdog_timeout=0.3)
    servo = sim.bus.servo(4)
    start = servo.present_position

    def moving_up() -> bool:  # repeated: a stalled bus thread may let one command expire unsent
        bus.submit(["wrist_flexion"], [VELOCITY], [], [1.0])
        return servo.present_position > start + 20 and servo.goal_position > servo.present_position

    assert wait_for(moving_up, "moving_up")
    # Never repeated from here on: the watchdog stops the joint short of the limit.
    assert wait_for(lambda: _servo(bus, "wrist_flexion").mode == "HOLD",
                    "_servo(bus, 'wrist_flexion').mode == 'HOLD'")
    assert wait_for(lambda: servo.goal_position < 3328 and not servo.moving,
                    "servo.goal_position < 3328 and not servo.moving")
    assert 2048 < servo.present_position < 3328
    assert bus.snapshot().watchdog_expiries >= 1


def test_bad_command_moves_nothing(rig) -> None:
    sim, bus = rig(BENTO)
    before = [s.goal_position for s in sim.bus.servos]
    with pytest.raises(CommandRejectedError):
        bus.submit(["elbow_flexion", "hand"], [POSITION, POSITION], [0.2, float("nan")], [])
    with pytest.raises(CommandRejectedError):
        bus.submit(["elbow"], [POSITION], [0.2], [])
    # A good command after the bad ones: once it is on the bus, the bad ones would have been too.
    bus.submit(["shoulder_rotation"], [POSITION], [0.2], [])
    wait_for(lambda: sim.bus.servo(1).goal_position == rad_to_ticks(0.2), "the later good command")
    assert [s.goal_position for s in sim.bus.servos][1:] == before[1:]
    assert bus.snapshot().rejected == 2


def test_missing_servo_stops_start_up_naming_the_joint(rig) -> None:
    sim, bus = rig(BENTO, start=False)
    sim.inject("missing", servo_id=4)
    with pytest.raises(StartupError, match=r"joint 'wrist_flexion' \(id 4\): no reply"):
        bus.connect(timeout=2.0)


def test_wrong_model_stops_start_up(rig) -> None:
    data = _data(BENTO)
    wrong = _data(BENTO)
    wrong["joints"][1]["model"] = "MX-28"
    _, bus = rig(data, sim_config=wrong, start=False)
    expected = r"joint 'elbow_flexion' \(id 2\): configured MX-106 .* reports 29"
    with pytest.raises(StartupError, match=expected):
        bus.connect(timeout=2.0)


def test_return_delay_written_at_start_up(rig) -> None:
    sim, _ = rig(BENTO, return_delay_us=None)  # the emulator starts at the factory 500 us
    assert all(s.get("return_delay_time") == 0 for s in sim.bus.servos)


def test_dropped_and_corrupt_replies_are_counted_and_marked_stale(rig) -> None:
    sim, bus = rig(BENTO)
    sim.inject("drop", servo_id=3, count=-1)
    assert wait_for(lambda: _servo(bus, "wrist_rotation").timeouts >= 3,
                    "_servo(bus, 'wrist_rotation').timeouts >= 3")
    snap = bus.snapshot()
    assert snap.servos[2].stale
    assert not any(s.stale for i, s in enumerate(snap.servos) if i != 2)
    sim.inject("clear")
    sim.inject("corrupt", servo_id=5, count=3)
    assert wait_for(lambda: _servo(bus, "hand").corrupt == 3, "_servo(bus, 'hand').corrupt == 3")
    assert wait_for(lambda: not _servo(bus, "hand").stale and not _servo(bus, "wrist_rotation").stale,
                    "not _servo(bus, 'hand').stale and not _servo(bus, 'wrist_rotation')...")


def test_alarm_latches_the_joint_until_it_clears(rig) -> None:
    sim, bus = rig(BENTO)
    sim.inject("alarm", servo_id=2, alarm="overload")
    assert wait_for(lambda: _servo(bus, "elbow_flexion").alarm, "_servo(bus, 'elbow_flexion').alarm")
    servo = _servo(bus, "elbow_flexion")
    assert "overload" in servo.alarm_reasons and servo.torque_limit == 0
    latched = bus.submit(["elbow_flexion", "hand"], [POSITION, POSITION], [0.4, 0.4], [])
    assert latched == ["elbow_flexion"]
    assert wait_for(lambda: sim.bus.servo(5).goal_position == rad_to_ticks(0.4),
                    "sim.bus.servo(5).goal_position == rad_to_ticks(0.4)")
    assert sim.bus.servo(2).goal_position != rad_to_ticks(0.4)  # written in the same sync write
    sim.inject("clear_alarm", servo_id=2)
    ok, message = bus.torque_enable(True)  # restores Torque Limit after the shutdown
    assert ok, message
    assert wait_for(lambda: not _servo(bus, "elbow_flexion").alarm, "not _servo(bus, 'elbow_flexion').alarm")
    bus.submit(["elbow_flexion"], [POSITION], [0.4], [])
    assert wait_for(lambda: sim.bus.servo(2).goal_position == rad_to_ticks(0.4),
                    "sim.bus.servo(2).goal_position == rad_to_ticks(0.4)")


def test_p2_alarm_shutdown_and_reboot_on_torque_on(rig) -> None:
    sim, bus = rig(MX2)
    sim.inject("alarm", servo_id=3, alarm="overheat")
    assert wait_for(lambda: _servo(bus, "wrist_rotation").alarm, "_servo(bus, 'wrist_rotation').alarm")
    assert "overheating" in _servo(bus, "wrist_rotation").alarm_reasons
    assert wait_for(lambda: not _servo(bus, "wrist_rotation").torque_enabled,
                    "not _servo(bus, 'wrist_rotation').torque_enabled")  # the shutdown cut torque
    sim.inject("clear_alarm", servo_id=3)
    ok, message = bus.torque_enable(True)
    assert ok, message
    assert wait_for(lambda: not _servo(bus, "wrist_rotation").alarm,
                    "not _servo(bus, 'wrist_rotation').alarm")
    assert sim.bus.servo(3).torque_enabled


def test_torque_off_stops_goal_writes_and_torque_on_holds(rig) -> None:
    sim, bus = rig(BENTO)
    ok, _ = bus.torque_enable(False)
    assert ok and not any(s.torque_enabled for s in sim.bus.servos)
    bus.submit(["shoulder_rotation"], [POSITION], [0.5], [])
    cycles = bus.snapshot().cycles
    # Three full cycles (each ends with the sync write) after the command: none wrote it.
    wait_for(lambda: bus.snapshot().cycles >= cycles + 3, "three bus cycles after the command")
    assert _servo(bus, "shoulder_rotation").mode == "POSITION"  # taken, only not written
    assert sim.bus.servo(1).goal_position != rad_to_ticks(0.5)
    ok, _ = bus.torque_enable(True)
    assert ok and all(s.torque_enabled for s in sim.bus.servos)
    assert sim.bus.servo(1).goal_position == sim.bus.servo(1).present_position
    assert sim.bus.servo(1).goal_speed == 5  # the slow torque-on speed


def test_vanished_port_reconnects_and_resumes(rig) -> None:
    sim, bus = rig(BENTO, reconnect_backoff=[0.05, 0.2])
    bus.submit(["hand"], [VELOCITY], [], [0.5])
    sim.inject("vanish", value=0.5)
    assert wait_for(lambda: not bus.snapshot().connected, "not bus.snapshot().connected")
    assert bus.snapshot().servos[4].stale
    assert wait_for(lambda: bus.snapshot().connected and bus.snapshot().reconnects == 1,
                    "bus.snapshot().connected and bus.snapshot().reconnects == 1")
    assert wait_for(lambda: not any(s.stale for s in bus.snapshot().servos),
                    "not any(s.stale for s in bus.snapshot().servos)")
    assert _servo(bus, "hand").mode == "HOLD"  # no stale command resumes after a reconnect
    bus.submit(["hand"], [POSITION], [0.3], [])
    assert wait_for(lambda: abs(sim.bus.servo(5).present_position - rad_to_ticks(0.3)) <= 2,
                    "abs(sim.bus.servo(5).present_position - rad_to_ticks(0.3)) <= 2")


def test_torque_switched_off_stays_off_after_a_reconnect(rig) -> None:
    sim, bus = rig(BENTO, reconnect_backoff=[0.05, 0.2])
    assert bus.torque_enable(False)[0]
    sim.inject("vanish", value=0.3)
    assert wait_for(lambda: not bus.snapshot().connected, "not bus.snapshot().connected")
    assert wait_for(lambda: bus.snapshot().connected and not any(s.stale for s in bus.snapshot().servos),
                    "bus.snapshot().connected and not any(s.stale for s in bus.snapshot(...")
    assert not any(s.torque_enabled for s in sim.bus.servos)


@pytest.mark.parametrize("behaviour, torque", [("hold", True), ("torque_off", False)])
def test_shutdown_behaviour(rig, behaviour: str, torque: bool) -> None:
    sim, bus = rig(BENTO, shutdown=behaviour)
    servo = sim.bus.servo(1)

    def moving_up() -> bool:  # repeated: a stalled bus thread may let one command expire unsent
        bus.submit(["shoulder_rotation"], [VELOCITY], [], [0.8])
        return servo.goal_position == 3073 and servo.moving

    wait_for(moving_up, "the shoulder moving towards its upper limit")
    message = bus.stop()
    assert all(s.torque_enabled == torque for s in sim.bus.servos), message
    if torque:
        assert wait_for(lambda: abs(servo.goal_position - servo.present_position) <= 15
                        and servo.goal_position < 3073, "the shoulder holding short of its limit")


def test_torque_off_at_shutdown_leaves_every_goal_at_the_present_position(rig) -> None:
    """Whatever turns torque on later must not drive a joint to the limit it was heading for."""
    sim, bus = rig(BENTO, shutdown="torque_off")
    servos = [sim.bus.servo(1), sim.bus.servo(4)]

    def moving() -> bool:  # slowly: a loaded machine may take a while between the read and torque off
        bus.submit(["shoulder_rotation", "wrist_flexion"], [VELOCITY, VELOCITY], [], [0.2, -0.2])
        return servos[0].goal_position > servos[0].present_position and \
            servos[1].goal_position < servos[1].present_position and all(s.moving for s in servos)

    wait_for(moving, "two joints moving towards their limits")
    bus.stop()
    for servo, joint in zip(sim.bus.servos, bus.arm.joints):
        assert not servo.torque_enabled
        # The goal is the position read just before it was written: within the joint's tolerance of
        # where it stopped, instead of the VELOCITY goal (a horizon's travel ahead) it was heading for.
        reach = joint.tolerance / RAD_PER_TICK
        assert abs(servo.goal_position - servo.present_position) <= reach, (
            joint.name, servo.goal_position, servo.present_position)


def test_state_read_does_not_use_group_bulk_read(rig, monkeypatch) -> None:
    """SDK >= 3.8.2 calls the P1 bulkReadTx with an extra argument; the bus must not depend on it."""

    def broken(*_args, **_kwargs):
        raise TypeError("Protocol1PacketHandler.bulkReadTx() takes 4 positional arguments but 5 were given")

    monkeypatch.setattr(dynamixel_sdk, "GroupBulkRead", broken)
    monkeypatch.setattr(dynamixel_sdk, "GroupSyncRead", broken)
    params = list(inspect.signature(dynamixel_sdk.Protocol1PacketHandler.bulkReadTx).parameters)
    assert params == ["self", "port", "param", "param_length"]
    _, bus = rig(BENTO)
    assert wait_for(lambda: bus.snapshot().cycles > 10 and not any(s.stale for s in bus.snapshot().servos),
                    "bus.snapshot().cycles > 10 and not any(s.stale for s in bus.snapsho...")


def test_reconfigure_applies_new_limits(rig) -> None:
    sim, bus = rig(BENTO)
    data = _data(BENTO)
    data["joints"][4]["max"] = 2400
    ok, message = bus.reconfigure(load_arm_config(data).with_port(bus.arm.bus.port))
    assert ok, message
    bus.submit(["hand"], [POSITION], [3.0], [])
    assert wait_for(lambda: sim.bus.servo(5).goal_position == 2400, "sim.bus.servo(5).goal_position == 2400")
    data["bus"]["protocol"] = 2.0
    assert not bus.can_reconfigure(load_arm_config(data))


def test_wire_limit_matches_the_bus_arithmetic() -> None:
    arm = load_arm_config(BENTO)
    assert 700 < wire_limit(arm, 0) < 760
    assert 240 < wire_limit(arm, 500) < 270


def test_p2_sync_read_with_the_sdk_4_signature(rig, monkeypatch) -> None:
    """dynamixel-sdk 4.x's P2 syncReadTx takes a fast_option argument; plain SYNC READ passes False."""
    original = dynamixel_sdk.Protocol2PacketHandler.syncReadTx
    options = []

    def sync_read_4x(self, port, start_address, data_length, param, param_length, fast_option):
        options.append(fast_option)
        return original(self, port, start_address, data_length, param, param_length)

    monkeypatch.setattr(dynamixel_sdk.Protocol2PacketHandler, "syncReadTx", sync_read_4x)
    _, bus = rig(MX2)
    assert wait_for(lambda: bus.snapshot().cycles > 10 and not any(s.stale for s in bus.snapshot().servos),
                    "bus.snapshot().cycles > 10 and not any(s.stale for s in bus.snapsho...")
    assert options and not any(options)


def test_publish_schedule_keeps_the_publish_rate_when_cycles_run_late() -> None:
    loop, publish = 1.0 / 200, 1.0 / 50

    def published(cycle_starts) -> list:
        schedule = PublishSchedule(publish, loop)
        return [round(t, 4) for t in cycle_starts if schedule.due(t)]

    on_time = [k * loop for k in range(41)]  # the times an on-time loop schedules
    assert published(on_time) == [round(k * publish, 4) for k in range(11)]
    # Cycles stretched to 11 ms by reply timeouts: every second cycle publishes (22 ms apart),
    # not every fourth (44 ms apart), as counting cycles would.
    assert published([k * 0.011 for k in range(9)]) == [0.0, 0.022, 0.044, 0.066, 0.088]
    # After a 1 s stall the schedule restarts instead of publishing a burst.
    assert published([0.0, 0.02, 1.02, 1.025, 1.03, 1.035, 1.04]) == [0.0, 0.02, 1.02, 1.04]


def test_stall_meter_counts_gaps_longer_than_its_threshold() -> None:
    meter = StallMeter()
    gaps = [meter.tick(t, 0.1) for t in (0.0, 0.005, 0.01, 13.01, 13.015, 13.2)]
    assert [None if g is None else round(g, 3) for g in gaps] == [None, None, None, 13.0, None, 0.185]
    assert (meter.count, round(meter.longest, 3), round(meter.last, 3)) == (2, 13.0, 0.185)
    meter.restart()  # a reconnect: the wait before the next cycle is not a stall
    assert meter.tick(20.0, 0.1) is None and meter.count == 2
