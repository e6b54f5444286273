"""The servo bus owner: one thread, one lock, one state read and one sync write per cycle.

Each cycle reads every servo's state with one BULK READ (Protocol 1.0, Torque Limit..Temperature)
or SYNC READ (2.0), then sends goal position and goal speed of every torque-enabled servo in one
SYNC WRITE. A new command is also written as soon as it arrives, so it reaches the bus without
waiting a whole cycle. The packets themselves are :mod:`bento_controller.driver.servo_link`'s.

Faults: a servo that does not answer or answers garbage is counted and marked stale; an alarm
(status error bits, or Torque Limit 0 after an alarm shutdown) latches its joint out of command
until the servo reports clear; a vanished port (USB unplugged) is reopened with exponential backoff
and the arm resumes holding where it is. No ROS here: the node wires this to topics and services.
"""

from __future__ import annotations

import collections
import logging
import threading
import time
from dataclasses import dataclass, field, replace
from typing import Callable, Sequence

import dynamixel_sdk as sdk

from bento_controller import control_table as ct
from bento_controller.config import ArmConfig
from bento_controller.driver.commands import CommandState
from bento_controller.driver.servo_link import P1_ALARM_BITS, PORT_ERRORS, ServoLink, StartupError, StateReply
from bento_controller.units import load_fraction, rad_s_per_unit, ticks_to_rad, units_to_speed

LOG = logging.getLogger("bento_controller.driver.bus")

# A servo is declared missing only after it has not answered for this long [s].
_PING_WINDOW_S = 1.0
_REQUEST_TIMEOUT_S = 5.0
_REBOOT_TIMEOUT_S = 1.0
_LATENCY_SAMPLES = 2000
# StartupError is part of this module's interface: the node catches it from here.
__all__ = ["BusSnapshot", "PublishSchedule", "ServoBusDriver", "ServoState", "StartupError"]


class PublishSchedule:
    """Which bus cycles publish: those scheduled once a publish period has passed.

    Kept on the times the loop scheduled its cycles for (not when they actually woke up), so an
    on-time loop publishes exactly every loop_rate/publish_rate-th cycle however late one of them
    wakes, and a loop slowed down by reply timeouts (which reschedules from "now") still publishes
    at the publish rate as far as its cycles allow; counting cycles would divide the rate too.
    """

    def __init__(self, period: float, loop_period: float):
        self.period = period
        self._early = 0.5 * loop_period  # rounding of the scheduled times: never a whole cycle early
        self._next = float("-inf")

    def due(self, scheduled: float) -> bool:
        if scheduled + self._early < self._next:
            return False
        self._next += self.period
        if self._next <= scheduled:  # fell behind (a stall): restart the schedule, no burst
            self._next = scheduled + self.period
        return True


@dataclass
class ServoState:
    """One servo as last read, in raw and joint units."""

    name: str
    id: int
    model_number: int = 0
    position: int | None = None  # [ticks]
    speed: int = 0  # [raw, signed]
    load: float = 0.0  # [fraction, joint direction]
    voltage: float = 0.0  # [V]
    temperature: float = 0.0  # [degC]
    error: int = 0  # P1 status error bits; P2 Hardware Error Status
    torque_limit: int = ct.P1_MAX_TORQUE_LIMIT
    torque_enabled: bool = False
    moving: bool = False
    goal_position: int | None = None
    goal_speed: int = 0
    angle: float = 0.0  # [rad]
    velocity: float = 0.0  # [rad/s]
    alarm: bool = False
    alarm_reasons: tuple[str, ...] = ()
    stale: bool = True
    timeouts: int = 0
    corrupt: int = 0
    reached: bool = False
    mode: str = "HOLD"
    alert: bool = False  # Protocol 2.0 status alert bit: Hardware Error Status has the reason

    @property
    def comm_errors(self) -> int:
        return self.timeouts + self.corrupt


@dataclass
class BusSnapshot:
    """Everything the node publishes, copied out of the bus thread in one piece."""

    stamp: float  # wall-clock time of the state read [s since the epoch]
    servos: list[ServoState]
    connected: bool
    loop_rate: float  # measured full cycles per second
    cycles: int
    reconnects: int
    rejected: int
    last_rejection: str
    watchdog_expiries: int
    port: str
    protocol: float
    shutdown: str
    last_error: str = ""


@dataclass
class _Request:
    action: Callable[[], tuple[bool, str]]
    done: threading.Event = field(default_factory=threading.Event)
    result: tuple[bool, str] = (False, "not run")


class ServoBusDriver:
    """Owns the serial port; every transaction happens on its thread, under ``lock``."""

    def __init__(self, arm: ArmConfig, on_publish: Callable[[BusSnapshot], None] | None = None,
                 port_factory: Callable[[str], sdk.PortHandler] = sdk.PortHandler,
                 clock: Callable[[], float] = time.monotonic):
        self.lock = threading.RLock()
        self._port_factory = port_factory
        self._clock = clock
        self._on_publish = on_publish
        self._stop = threading.Event()
        self._wake = threading.Event()
        self._thread: threading.Thread | None = None
        self._requests: collections.deque[_Request] = collections.deque()
        self.connected = False
        self.reconnects = 0
        self.cycles = 0
        self.last_error = ""
        self._rate_window: collections.deque[float] = collections.deque()
        self._pending_since: float | None = None
        # Command-to-bus latency samples [s]: from submit() to the sync write carrying it.
        self.latencies: collections.deque[float] = collections.deque(maxlen=_LATENCY_SAMPLES)
        self._setup(arm)

    # -- configuration -------------------------------------------------------------------------
    def _setup(self, arm: ArmConfig) -> None:
        self.arm = arm
        self.protocol = arm.bus.protocol
        self.link = ServoLink(arm, self._port_factory, self._clock)
        self.tables = self.link.tables
        reference = self.tables[0]
        self.speed_unit = rad_s_per_unit(reference)
        max_units = ct.P1_MAX_MOVING_SPEED if self.protocol == ct.PROTOCOL_1 else \
            int(reference["velocity_limit"].default or ct.P1_MAX_MOVING_SPEED)
        self.commands = CommandState(arm, self.speed_unit, max_units, arm.bus.watchdog_timeout)
        self.servos = [ServoState(name=j.name, id=j.id) for j in arm.joints]
        self._max_torque = [ct.P1_MAX_TORQUE_LIMIT] * len(arm.joints)
        self._period = 1.0 / arm.bus.loop_rate
        self._publishing = PublishSchedule(1.0 / arm.bus.publish_rate, self._period)
        self._torque_wanted = False

    def can_reconfigure(self, arm: ArmConfig) -> bool:
        """Whether ``arm`` differs only in joint limits/speeds/rates (no new port, protocol or servos)."""
        old, new = self.arm.bus, arm.bus
        same_bus = (old.port, old.baud, old.protocol) == (new.port, new.baud, new.protocol)
        same_servos = [(j.name, j.id, j.model) for j in self.arm.joints] == \
            [(j.name, j.id, j.model) for j in arm.joints]
        return same_bus and same_servos

    def reconfigure(self, arm: ArmConfig) -> tuple[bool, str]:
        """Apply new limits/speeds on the bus thread; every joint then holds where it is."""
        if not self.can_reconfigure(arm):
            return False, "port, baud, protocol or servos changed: the bus has to be restarted"

        def action() -> tuple[bool, str]:
            self.arm = arm
            self.commands.reconfigure(arm, self._present())
            self._period = 1.0 / arm.bus.loop_rate
            self._publishing = PublishSchedule(1.0 / arm.bus.publish_rate, self._period)
            return True, "configuration reloaded; every joint holds"

        return self._call(action)

    # -- life cycle ----------------------------------------------------------------------------
    def connect(self, timeout: float) -> None:
        """Open the port (waiting up to ``timeout`` for it to appear) and check every servo.

        Raises StartupError naming the joint for a missing servo or a wrong model.
        """
        deadline = self._clock() + timeout
        backoff = self.arm.bus.reconnect_backoff[0]
        waited = False
        while True:
            try:
                self.link.open()
                break
            except PORT_ERRORS as exc:
                if self._clock() + backoff > deadline:
                    raise StartupError(f"cannot open {self.arm.bus.port}: {exc} (is the adapter plugged in "
                                       "and its udev rule installed? another device: port:=...)") from exc
                # Normal while an emulator or a freshly plugged adapter comes up: say it once.
                (LOG.debug if waited else LOG.info)("waiting up to %.0f s for %s: %s", timeout,
                                                    self.arm.bus.port, exc)
                waited = True
                time.sleep(backoff)
                backoff = min(2 * backoff, self.arm.bus.reconnect_backoff[1])
        try:
            with self.lock:
                self._check_servos(strict=True)
                self._configure_servos()
                self._torque_wanted = any(s.torque_enabled for s in self.servos)
                self._read_state()
                self.commands.hold(self._present())
                if self.arm.bus.torque_on_start:
                    ok, message = self._torque_on()
                    if not ok:
                        raise StartupError(message)
        except PORT_ERRORS as exc:
            self._close()
            raise StartupError(f"lost {self.arm.bus.port} during start-up: {exc}") from exc
        except StartupError:
            self._close()
            raise
        self.connected = True

    def start(self) -> None:
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="servo_bus", daemon=True)
        self._thread.start()

    def stop(self, shutdown: str | None = None) -> str:
        """Stop the bus thread, apply the shutdown behaviour (default: the configured one), close."""
        behaviour = shutdown or self.arm.bus.shutdown
        self._stop.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None
        message = "port already closed; the servos keep their last goal"
        with self.lock:
            if self.link.is_open and self.connected:
                try:
                    if behaviour == "torque_off":
                        _, message = self._torque_off()
                    else:
                        self.commands.hold(self._present())
                        self._write_goals(force=False)
                        message = "holding every joint at its present position; torque stays on"
                except PORT_ERRORS as exc:
                    message = f"shutdown behaviour {behaviour!r} failed, port lost: {exc}"
            self._close()
        LOG.info("shutdown (%s): %s", behaviour, message)
        return message

    # -- services (run on the bus thread) ------------------------------------------------------
    def torque_enable(self, enable: bool) -> tuple[bool, str]:
        return self._call(self._torque_on if enable else self._torque_off)

    def hold(self) -> tuple[bool, str]:
        def action() -> tuple[bool, str]:
            self.commands.hold(self._present())
            self._write_goals()
            return True, "every joint holds its present position"

        return self._call(action)

    def submit(self, names: Sequence[str], modes: Sequence[int], positions: Sequence[float],
               velocities: Sequence[float]) -> list[str]:
        """Apply a JointCommand (CommandRejectedError if it is bad); returns joints latched by alarms."""
        latched = self.commands.submit(names, modes, positions, velocities, self._clock(), self._present())
        if self._pending_since is None:
            self._pending_since = self._clock()
        self._wake.set()
        return latched

    def snapshot(self) -> BusSnapshot:
        with self.lock:
            return self._snapshot(time.time())

    def _call(self, action: Callable[[], tuple[bool, str]]) -> tuple[bool, str]:
        if self._thread is None or not self._thread.is_alive():
            with self.lock:
                return self._guarded(action)
        request = _Request(action)
        self._requests.append(request)
        self._wake.set()
        if not request.done.wait(_REQUEST_TIMEOUT_S):
            return False, "the bus thread did not answer in time"
        return request.result

    def _guarded(self, action: Callable[[], tuple[bool, str]]) -> tuple[bool, str]:
        if not self.connected and not self.link.is_open:
            return False, f"{self.arm.bus.port} is disconnected"
        try:
            return action()
        except PORT_ERRORS as exc:
            self._lost(exc)
            return False, f"port lost: {exc}"

    # -- the thread ----------------------------------------------------------------------------
    def _run(self) -> None:
        next_cycle = self._clock()
        while not self._stop.is_set():
            if not self.connected:
                self._reconnect()
                next_cycle = self._clock()
                continue
            with self.lock:
                self._run_requests()
                try:
                    self._cycle(next_cycle)
                except PORT_ERRORS as exc:
                    self._lost(exc)
                    continue
            next_cycle += self._period
            now = self._clock()
            if next_cycle < now:
                next_cycle = now  # an overrun (timeouts): start again from now rather than burst
            self._wait_until(next_cycle)

    def _wait_until(self, deadline: float) -> None:
        while not self._stop.is_set():
            remaining = deadline - self._clock()
            if remaining <= 0:
                return
            if self._wake.wait(remaining):
                self._wake.clear()
                with self.lock:
                    self._run_requests()
                    if self._pending_since is not None and self.connected:
                        try:
                            self._write_goals()
                        except PORT_ERRORS as exc:
                            self._lost(exc)
                            return

    def _run_requests(self) -> None:
        while self._requests:
            request = self._requests.popleft()
            request.result = self._guarded(request.action)
            request.done.set()

    def _cycle(self, scheduled: float) -> None:
        """One state read + sync write; ``scheduled`` is when the loop meant it to start."""
        self._read_state()
        self._update_alarms()
        self._write_goals()
        self.cycles += 1
        now = self._clock()
        self._rate_window.append(now)
        while self._rate_window and now - self._rate_window[0] > 1.0:
            self._rate_window.popleft()
        if self._on_publish is not None and self._publishing.due(scheduled):
            self._on_publish(self._snapshot(time.time()))

    @property
    def loop_rate(self) -> float:
        window = self._rate_window
        if len(window) < 2:
            return 0.0
        return (len(window) - 1) / max(window[-1] - window[0], 1e-9)

    def _snapshot(self, stamp: float) -> BusSnapshot:
        for index, servo in enumerate(self.servos):
            servo.reached = self.commands.reached(index, servo.position)
            servo.mode = self.commands.mode_name(index)
        return BusSnapshot(
            stamp=self.link.read_stamp or stamp, servos=[replace(s) for s in self.servos],
            connected=self.connected, loop_rate=self.loop_rate, cycles=self.cycles,
            reconnects=self.reconnects, rejected=self.commands.rejected,
            last_rejection=self.commands.last_rejection, watchdog_expiries=self.commands.watchdog_expiries,
            port=self.arm.bus.port, protocol=self.protocol, shutdown=self.arm.bus.shutdown,
            last_error=self.last_error)

    # -- port ----------------------------------------------------------------------------------
    def _close(self) -> None:
        self.link.close()
        self.connected = False

    def _lost(self, exc: BaseException) -> None:
        self.last_error = f"port lost: {exc}"
        if self._stop.is_set():
            # Stopping anyway (the emulator of a roslaunch may go first): not worth an alarm.
            LOG.info("%s closed while stopping: %s", self.arm.bus.port, exc)
        else:
            LOG.error("%s: %s; reconnecting", self.arm.bus.port, exc)
        self._close()
        for servo in self.servos:
            servo.stale = True

    def _reconnect(self) -> None:
        low, high = self.arm.bus.reconnect_backoff
        backoff = low
        while not self._stop.is_set():
            try:
                with self.lock:
                    self.link.open()
                    self._check_servos(strict=False)
                    self._read_state()
                    self.commands.hold(self._present())
                    self.connected = True
                    self.reconnects += 1
                    # Torque goes back to what was asked for last: never on behind the back of
                    # someone who switched it off.
                    if self._torque_wanted:
                        ok, message = self._torque_on()
                        if not ok:
                            LOG.warning("after the reconnect: %s", message)
                    self._run_requests()
                LOG.info("%s reconnected; every joint holds its present position", self.arm.bus.port)
                self.last_error = ""
                return
            except (*PORT_ERRORS, StartupError) as exc:
                self._close()
                self.last_error = f"reconnecting to {self.arm.bus.port}: {exc}"
                LOG.warning("%s; next attempt in %.1f s", self.last_error, backoff)
            with self.lock:
                self._run_requests()  # services answer "disconnected" instead of hanging
            self._stop.wait(backoff)
            backoff = min(2.0 * backoff, high)

    # -- start-up checks -----------------------------------------------------------------------
    def _check_servos(self, strict: bool) -> None:
        problems = []
        for index, (joint, table, servo) in enumerate(zip(self.arm.joints, self.tables, self.servos)):
            # Reading Model Number is the SDK's ping without its unchecked second reply.
            deadline = self._clock() + _PING_WINDOW_S
            while True:
                model, result = self.link.read(index, "model_number")
                if model is not None or self._clock() > deadline:
                    break
            if model is None:
                problems.append(f"joint '{joint.name}' (id {joint.id}): no reply to ping "
                                f"({self.link.result_text(result)})")
                continue
            servo.model_number = model
            if model != table.model_number:
                try:
                    found = ct.table_for_model_number(model)
                    reported = f"{found.model} on Protocol {found.protocol:.1f}"
                except ValueError:
                    reported = "an unknown model"
                problems.append(f"joint '{joint.name}' (id {joint.id}): configured {joint.model} "
                                f"(model number {table.model_number}) but the servo reports {model} "
                                f"({reported})")
        if problems and strict:
            raise StartupError("servo check failed:\n  " + "\n  ".join(problems))
        for problem in problems:
            LOG.warning(problem)

    def _configure_servos(self) -> None:
        """Torque state, Max Torque, angle-limit sanity and the optional Return Delay Time."""
        delay = self.arm.bus.return_delay_us
        for index, joint in enumerate(self.arm.joints):
            enabled = self.link.read_register(index, "torque_enable")
            self.servos[index].torque_enabled = bool(enabled)
            if self.protocol == ct.PROTOCOL_1:
                max_torque = self.link.read_register(index, "max_torque")
                if max_torque:
                    self._max_torque[index] = max_torque
            low = self.link.read_register(index, "min_position_limit")
            high = self.link.read_register(index, "max_position_limit")
            if low is not None and high is not None and (joint.min < low or joint.max > high):
                LOG.warning("joint '%s' (id %d): configured limits %d-%d exceed the servo's own %d-%d; "
                            "goals outside them raise the angle-limit alarm", joint.name, joint.id,
                            joint.min, joint.max, low, high)
            if delay is None:
                continue
            units = int(delay / (ct.RETURN_DELAY_UNIT_S * 1e6))
            current = self.link.read_register(index, "return_delay_time")
            if current == units:
                continue
            if self.protocol == ct.PROTOCOL_2 and enabled:
                LOG.warning("joint '%s': Return Delay Time left at %s units (an EEPROM write on "
                            "Protocol 2.0 needs torque off)", joint.name, current)
                continue
            ok, message = self.link.write_register(index, "return_delay_time", units)
            if ok:
                LOG.info("joint '%s': Return Delay Time %s -> %d us", joint.name,
                         "?" if current is None else int(current * ct.RETURN_DELAY_UNIT_S * 1e6), delay)
            else:
                LOG.warning(message)

    # -- torque --------------------------------------------------------------------------------
    def _torque_on(self) -> tuple[bool, str]:
        """Safe torque-on: goal = present position at a slow speed first, then Torque Enable."""
        self._torque_wanted = True
        self._read_state()
        if self.protocol == ct.PROTOCOL_2 and any(s.alert for s in self.servos):
            self._reboot_shut_down()
            self._read_state()
        present = self._present()
        failures = [s.name for s, p in zip(self.servos, present) if p is None]
        if failures:
            return False, f"no present position for {', '.join(failures)}: torque left as it was"
        self.commands.hold(present, speed=self.arm.bus.torque_on_speed)
        if self.protocol == ct.PROTOCOL_1:
            for index, servo in enumerate(self.servos):
                if servo.torque_limit == 0:
                    ok, message = self.link.write_register(index, "torque_limit", self._max_torque[index])
                    if ok:
                        LOG.info("joint '%s': Torque Limit restored after an alarm shutdown", servo.name)
                    else:
                        LOG.warning(message)
        self._write_goals(force=True)
        return self._write_torque_enable(True, "torque on; every joint holds its present position")

    def _reboot_shut_down(self) -> None:
        """Protocol 2.0 keeps an alarm shutdown until REBOOT; a torque-on request is that request."""
        for index, servo in enumerate(self.servos):
            if not servo.alert:
                continue
            LOG.info("joint '%s': reboot after an alarm shutdown (%s)", servo.name, self.link.reboot(index))
            deadline = self._clock() + _REBOOT_TIMEOUT_S
            while self._clock() < deadline:
                if self.link.read_register(index, "model_number") is not None:
                    break

    def _torque_off(self) -> tuple[bool, str]:
        """Goal = present position on every servo, then Torque Enable 0.

        A goal left where a command was heading (a limit, in VELOCITY mode) would drive the joint
        there as soon as anything turns its torque back on.
        """
        self._torque_wanted = False
        self._read_state()
        self.commands.hold(self._present())
        self._write_goals(force=False)
        return self._write_torque_enable(False, f"torque off on {len(self.servos)} servos")

    def _write_torque_enable(self, enable: bool, done: str) -> tuple[bool, str]:
        """Torque Enable on every servo; every refusal is reported, not just the first."""
        problems = []
        for index, servo in enumerate(self.servos):
            ok, message = self.link.write_register(index, "torque_enable", int(enable))
            if ok:
                servo.torque_enabled = enable
            else:
                problems.append(message)
        return (False, "; ".join(problems)) if problems else (True, done)

    # -- the cycle -----------------------------------------------------------------------------
    def _present(self) -> list[int | None]:
        return [s.position for s in self.servos]

    def _read_state(self) -> None:
        """One state read for every servo; each reply is decoded, each missing one counted."""
        replies: list[StateReply] = self.link.read_state()
        for index, reply in enumerate(replies):
            if reply.block is None:
                self._mark_failed(index, corrupt=reply.corrupt)
            else:
                self._decode(index, reply.block, reply.error)
        if self.protocol == ct.PROTOCOL_2:
            self._read_hardware_errors()

    def _mark_failed(self, index: int, corrupt: bool) -> None:
        servo = self.servos[index]
        servo.stale = True
        if corrupt:
            servo.corrupt += 1
        else:
            servo.timeouts += 1

    def _decode(self, index: int, block: bytes, status_error: int) -> None:
        table, joint, servo = self.tables[index], self.arm.joints[index], self.servos[index]
        raw = table.decode_state(block)
        servo.position = raw["present_position"] & 0xFFFF if self.protocol == ct.PROTOCOL_1 else \
            ct.to_signed(raw["present_position"], 32)
        servo.speed = table.decode_speed(raw["present_speed"])
        servo.load = load_fraction(table, raw["present_load"], joint.direction)
        servo.voltage = raw["present_voltage"] * ct.VOLTAGE_UNIT_V
        servo.temperature = float(raw["present_temperature"])
        servo.angle = ticks_to_rad(servo.position, joint.direction, joint.offset)
        servo.velocity = units_to_speed(servo.speed, self.speed_unit, joint.direction)
        if self.protocol == ct.PROTOCOL_1:
            servo.torque_limit = raw["torque_limit"]
            servo.error = status_error
            servo.moving = servo.speed != 0
        else:
            servo.moving = bool(raw["moving"])
            if not status_error & ct.P2_ERROR_ALERT:
                servo.error = 0
            servo.torque_limit = 0 if status_error & ct.P2_ERROR_ALERT else ct.P1_MAX_TORQUE_LIMIT
            servo.alert = bool(status_error & ct.P2_ERROR_ALERT)
        servo.stale = False

    def _read_hardware_errors(self) -> None:
        """Protocol 2.0 alert: the reason, and whether the alarm shutdown switched torque off."""
        for index, servo in enumerate(self.servos):
            if servo.alert and not servo.stale:
                status = self.link.read_register(index, "hardware_error_status")
                if status is not None:
                    servo.error = status
                enabled = self.link.read_register(index, "torque_enable")
                if enabled is not None:
                    servo.torque_enabled = bool(enabled)

    def _update_alarms(self) -> None:
        for index, servo in enumerate(self.servos):
            if servo.stale:
                continue
            if self.protocol == ct.PROTOCOL_1:
                reasons = ct.describe_p1_error(servo.error & P1_ALARM_BITS)
                if servo.torque_limit == 0:
                    reasons.append("alarm shutdown (Torque Limit 0)")
            else:
                reasons = ct.describe_hardware_error(servo.error)
                if servo.alert and not reasons:
                    reasons = ["hardware alert"]
            if reasons and not servo.alarm:
                LOG.error("joint '%s' (id %d) alarm: %s; it is held and takes no commands until the servo "
                          "reports clear (after an alarm shutdown: remove the cause, then torque on)",
                          servo.name, servo.id, ", ".join(reasons))
                self.commands.latch(index, servo.position)
            elif not reasons and servo.alarm:
                LOG.info("joint '%s' (id %d): alarm cleared; holding until the next command", servo.name,
                         servo.id)
                self.commands.release(index)
            servo.alarm = bool(reasons)
            servo.alarm_reasons = tuple(reasons)

    def _write_goals(self, force: bool = False) -> None:
        """One SYNC WRITE of goal position + goal speed for every torque-enabled servo."""
        pending = self._pending_since
        targets = self.commands.targets(self._clock(), self._present())
        goals = []
        for index, (servo, target) in enumerate(zip(self.servos, targets)):
            if target is None or not (servo.torque_enabled or force):
                continue
            goal, speed = target
            goals.append((index, goal, speed))
            servo.goal_position, servo.goal_speed = goal, speed
        if goals:
            self.link.sync_write(goals)
        if pending is not None:
            self.latencies.append(self._clock() - pending)
            self._pending_since = None

