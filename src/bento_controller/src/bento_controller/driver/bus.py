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

from bento_common.errors import StartupError
from bento_controller import control_table as ct
from bento_controller.config import ArmConfig
from bento_controller.driver import startup
from bento_controller.driver.bus_state import BusSnapshot, ServoState
from bento_controller.driver.commands import CommandState
from bento_controller.driver.cycle_timing import PublishSchedule, RateMeter, StallMeter
from bento_controller.driver.servo_link import PORT_ERRORS, ServoLink, StateReply
from bento_controller.units import rad_s_per_unit

LOG = logging.getLogger("bento_controller.driver.bus")

_REQUEST_TIMEOUT_S = 5.0
_REBOOT_TIMEOUT_S = 1.0
_LATENCY_SAMPLES = 2000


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
        self._rate = RateMeter()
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
        self.speed_unit = rad_s_per_unit(self.tables[0])
        self.commands = CommandState(arm, self.speed_unit, self.tables[0].goal_speed_limit,
                                     arm.bus.watchdog_timeout)
        self.servos = [ServoState(name=j.name, id=j.id) for j in arm.joints]
        self._max_torque = [ct.P1_MAX_TORQUE_LIMIT] * len(arm.joints)
        self._period = 1.0 / arm.bus.loop_rate
        self._publishing = PublishSchedule(1.0 / arm.bus.publish_rate, self._period)
        self.stalls = StallMeter()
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
        startup.open_port(self.link, timeout, self._clock)
        try:
            with self.lock:
                startup.check_servos(self.link, self.servos, self._clock, strict=True)
                startup.configure_servos(self.link, self.servos, self._max_torque)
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
                self.stalls.restart()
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
        self.stalls.tick(self._clock(), self.arm.bus.velocity_horizon)
        self._read_state()
        self._update_alarms()
        self._write_goals()
        self.cycles += 1
        self._rate.tick(self._clock())
        if self._on_publish is not None and self._publishing.due(scheduled):
            self._on_publish(self._snapshot(time.time()))

    @property
    def loop_rate(self) -> float:
        """Full cycles per second over the last second."""
        return self._rate.rate

    def _snapshot(self, stamp: float) -> BusSnapshot:
        for index, servo in enumerate(self.servos):
            servo.reached = self.commands.reached(index, servo.position)
            servo.mode = self.commands.mode_name(index)
        return BusSnapshot(
            stamp=self.link.read_stamp or stamp, servos=[replace(s) for s in self.servos],
            connected=self.connected, loop_rate=self.loop_rate, cycles=self.cycles,
            reconnects=self.reconnects, rejected=self.commands.rejected,
            last_rejection=self.commands.last_rejection, watchdog_expiries=self.commands.watchdog_expiries,
            stalls=self.stalls.count, last_stall=self.stalls.last, longest_stall=self.stalls.longest,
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
                    startup.check_servos(self.link, self.servos, self._clock, strict=False)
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
        for servo, table, joint, reply in zip(self.servos, self.tables, self.arm.joints, replies):
            if reply.block is None:
                servo.mark_failed(corrupt=reply.corrupt)
            else:
                servo.decode(table, joint, reply.block, reply.error, self.speed_unit)
        if self.protocol == ct.PROTOCOL_2:
            self._read_hardware_errors()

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
            reasons = servo.alarm_causes(self.protocol)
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

