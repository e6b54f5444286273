"""The start-up of a bus: waiting for its port, checking that every configured servo is there and of
the configured model, and the settings the driver writes or verifies before it takes control.

The servo checks run once per connect (strictly) and after each reconnect (as warnings), always
under the bus's lock; :class:`bento_controller.driver.bus.ServoBusDriver` sequences them.
"""

from __future__ import annotations

import logging
import time
from typing import Callable, Sequence

from bento_common.errors import StartupError
from bento_controller import control_table as ct
from bento_controller.config import JointConfig
from bento_controller.driver.bus_state import ServoState
from bento_controller.driver.servo_link import PORT_ERRORS, ServoLink

LOG = logging.getLogger("bento_controller.driver.startup")

# A servo is declared missing only after it has not answered for this long [s].
PING_WINDOW_S = 1.0


def open_port(link: ServoLink, timeout: float, clock: Callable[[], float]) -> None:
    """Open the link's port, waiting up to ``timeout`` for it to appear (StartupError if it does not)."""
    bus = link.arm.bus
    deadline = clock() + timeout
    backoff = bus.reconnect_backoff[0]
    waited = False
    while True:
        try:
            link.open()
            return
        except PORT_ERRORS as exc:
            if clock() + backoff > deadline:
                raise StartupError(f"cannot open {bus.port}: {exc} (is the adapter plugged in "
                                   "and its udev rule installed? another device: port:=...)") from exc
            # Normal while an emulator or a freshly plugged adapter comes up: say it once.
            (LOG.debug if waited else LOG.info)("waiting up to %.0f s for %s: %s", timeout, bus.port, exc)
            waited = True
            time.sleep(backoff)
            backoff = min(2 * backoff, bus.reconnect_backoff[1])


def check_servos(link: ServoLink, servos: Sequence[ServoState], clock: Callable[[], float],
                 strict: bool) -> None:
    """Fill in each servo's Model Number; every missing or wrong servo is a StartupError when
    ``strict``, else a warning."""
    problems = []
    for index, servo in enumerate(servos):
        model, problem = identify(link, index, clock)
        if model is not None:
            servo.model_number = model
        if problem:
            problems.append(problem)
    if problems and strict:
        raise StartupError("servo check failed:\n  " + "\n  ".join(problems))
    for problem in problems:
        LOG.warning(problem)


def identify(link: ServoLink, index: int, clock: Callable[[], float]) -> tuple[int | None, str]:
    """(Model Number or None, problem or "") of joint ``index``'s servo."""
    joint, table = link.arm.joints[index], link.tables[index]
    # Reading Model Number is the SDK's ping without its unchecked second reply.
    deadline = clock() + PING_WINDOW_S
    while True:
        model, result = link.read(index, "model_number")
        if model is not None or clock() > deadline:
            break
    if model is None:
        return None, f"joint '{joint.name}' (id {joint.id}): no reply to ping ({link.result_text(result)})"
    if model == table.model_number:
        return model, ""
    try:
        found = ct.table_for_model_number(model)
        reported = f"{found.model} on Protocol {found.protocol:.1f}"
    except ValueError:
        reported = "an unknown model"
    return model, (f"joint '{joint.name}' (id {joint.id}): configured {joint.model} (model number "
                   f"{table.model_number}) but the servo reports {model} ({reported})")


def check_limits(link: ServoLink, index: int, joint: JointConfig) -> None:
    """Warn when the configured limits exceed the servo's own angle limits."""
    low = link.read_register(index, "min_position_limit")
    high = link.read_register(index, "max_position_limit")
    if low is not None and high is not None and (joint.min < low or joint.max > high):
        LOG.warning("joint '%s' (id %d): configured limits %d-%d exceed the servo's own %d-%d; "
                    "goals outside them raise the angle-limit alarm", joint.name, joint.id,
                    joint.min, joint.max, low, high)


def set_return_delay(link: ServoLink, index: int, delay_us: int, torque_enabled: bool) -> None:
    """Write Return Delay Time when it differs (not on Protocol 2.0 with torque on: EEPROM)."""
    joint = link.arm.joints[index]
    units = int(delay_us / (ct.RETURN_DELAY_UNIT_S * 1e6))
    current = link.read_register(index, "return_delay_time")
    if current == units:
        return
    if link.protocol == ct.PROTOCOL_2 and torque_enabled:
        LOG.warning("joint '%s': Return Delay Time left at %s units (an EEPROM write on "
                    "Protocol 2.0 needs torque off)", joint.name, current)
        return
    ok, message = link.write_register(index, "return_delay_time", units)
    if ok:
        LOG.info("joint '%s': Return Delay Time %s -> %d us", joint.name,
                 "?" if current is None else int(current * ct.RETURN_DELAY_UNIT_S * 1e6), delay_us)
    else:
        LOG.warning(message)


def configure_servos(link: ServoLink, servos: Sequence[ServoState], max_torque: list[int]) -> None:
    """Torque state, Max Torque (kept in ``max_torque``), angle-limit sanity and the optional
    Return Delay Time of every servo."""
    for index, servo in enumerate(servos):
        servo.torque_enabled, servo_max = configure(link, index)
        if servo_max:
            max_torque[index] = servo_max


def configure(link: ServoLink, index: int) -> tuple[bool, int | None]:
    """(torque enabled, Max Torque on Protocol 1.0 or None) of joint ``index``'s servo, after the
    limit check and the optional Return Delay Time."""
    enabled = bool(link.read_register(index, "torque_enable"))
    max_torque = link.read_register(index, "max_torque") if link.protocol == ct.PROTOCOL_1 else None
    check_limits(link, index, link.arm.joints[index])
    if link.arm.bus.return_delay_us is not None:
        set_return_delay(link, index, link.arm.bus.return_delay_us, enabled)
    return enabled, max_torque
