"""The servo bus as a packet-in, replies-out machine: what a chain of MX servos answers, and when.

It holds one :class:`~bento_controller.emulator.servo_model.SimulatedServo` per configured joint and answers
decoded instruction packets the way the servos would on a shared half-duplex bus: broadcasts get
no reply, BULK READ / SYNC READ replies come one status packet per listed ID in the listed order,
an ID that is not on the bus never answers, and each reply carries the servo's Return Delay Time.
Faults (a missing servo, dropped or corrupted replies, added latency, alarms) are injected here.
There is no I/O and no clock in this module; :mod:`bento_controller.emulator.dynamixel_sim` puts it on a
pseudo-terminal and turns ``Reply.delay_s`` and the packet sizes into wire time.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Mapping, Sequence

from bento_controller.config import load_arm_config
from bento_controller.control_table import BROADCAST_ID, PROTOCOL_1, normalize_protocol
from bento_controller.emulator import protocol as pr
from bento_controller.emulator.servo_memory import ACCESS_DENIED, ACCESS_LIMIT, AccessError
from bento_controller.emulator.servo_model import SimulatedServo
from bento_controller.servo_errors import (
    ERROR_CHECKSUM,
    ERROR_INSTRUCTION,
    ERROR_RANGE,
    P2_ERROR_ACCESS,
    P2_ERROR_CRC,
    P2_ERROR_DATA_LENGTH,
    P2_ERROR_DATA_LIMIT,
    P2_ERROR_DATA_RANGE,
    P2_ERROR_INSTRUCTION,
)

MAX_READ_REPLY = 240  # longest data a refused read is padded to (fits both protocols' status packets)
STATUS_RETURN_PING_ONLY = 0
STATUS_RETURN_READ = 1

_P2_ACCESS_CODES = {ACCESS_DENIED: P2_ERROR_ACCESS, ACCESS_LIMIT: P2_ERROR_DATA_LIMIT}


@dataclass(frozen=True)
class Reply:
    """One status packet to put on the bus, ``delay_s`` after the bus went quiet."""

    servo_id: int
    data: bytes
    delay_s: float


class EmulatedServoBus:
    """The servos on one bus plus its fault state; call :meth:`handle` for every instruction packet."""

    def __init__(self, servos: Sequence[SimulatedServo], protocol: object = PROTOCOL_1, baud: int = 1000000):
        self.protocol = normalize_protocol(protocol)
        self.baud = int(baud)
        for servo in servos:
            if servo.protocol != self.protocol:
                raise ValueError(
                    f"servo {servo.id} speaks protocol {servo.protocol}, the bus {self.protocol}"
                )
        ids = [s.id for s in servos]
        if len(set(ids)) != len(ids):
            raise ValueError(f"duplicate servo IDs on the bus: {sorted(ids)}")
        self.servos = list(servos)
        self.missing: set[int] = set()
        self.latency_s = 0.0
        self._drop: dict[int | None, int] = {}
        self._corrupt: dict[int | None, int] = {}
        self._registered: dict[int, tuple[int, bytes]] = {}
        self.replies_dropped = 0
        self.replies_corrupted = 0
        self.packets_handled = 0

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_arm_config(
        cls,
        config: Any,
        protocol: object | None = None,
        return_delay_us: int | None = None,
    ) -> EmulatedServoBus:
        """Servos for every joint of an arm configuration (a path, a mapping or an ``ArmConfig``).

        The joint limits become the EEPROM angle limits. ``return_delay_us`` sets every servo's
        Return Delay Time; None leaves the factory 500 us (the driver writes its own at start-up).
        """
        arm = _arm_config(config)
        bus_protocol = arm.bus.protocol if protocol is None else normalize_protocol(protocol)
        servos = [
            SimulatedServo(
                joint.model,
                servo_id=joint.id,
                protocol=bus_protocol,
                min_position=joint.min,
                max_position=joint.max,
                return_delay_us=return_delay_us,
                baud=arm.bus.baud,
            )
            for joint in arm.joints
        ]
        return cls(servos, bus_protocol, arm.bus.baud)

    # ------------------------------------------------------------------ servos
    def servo(self, servo_id: int) -> SimulatedServo:
        """The servo with this ID (present or removed); KeyError if there is none."""
        for servo in self.servos:
            if servo.id == servo_id:
                return servo
        raise KeyError(f"no servo with ID {servo_id} on the bus")

    def _listening(self, servo_id: int) -> SimulatedServo | None:
        if servo_id in self.missing:
            return None
        for servo in self.servos:
            if servo.id == servo_id:
                return servo if servo.baud() == self.baud else None
        return None

    def _present(self) -> list[SimulatedServo]:
        return [s for s in self.servos if s.id not in self.missing and s.baud() == self.baud]

    def advance(self, dt: float) -> None:
        for servo in self.servos:
            servo.advance(dt)

    # ------------------------------------------------------------------ faults
    def remove_servo(self, servo_id: int) -> None:
        """The servo stops answering and hears nothing (unplugged from the chain)."""
        self.servo(servo_id)
        self.missing.add(servo_id)

    def restore_servo(self, servo_id: int) -> None:
        self.missing.discard(servo_id)

    def drop_replies(self, servo_id: int | None = None, count: int = 1) -> None:
        """Lose the next ``count`` replies of ``servo_id`` (any servo when None); -1 = until cleared."""
        self._drop[servo_id] = int(count)

    def corrupt_replies(self, servo_id: int | None = None, count: int = 1) -> None:
        """Flip a bit in the checksum/CRC of the next ``count`` replies (-1 = until cleared)."""
        self._corrupt[servo_id] = int(count)

    def set_latency(self, seconds: float) -> None:
        """Extra delay before every reply, on top of Return Delay Time [s]."""
        if not seconds >= 0.0:
            raise ValueError(f"latency must be >= 0 s, got {seconds!r}")
        self.latency_s = float(seconds)

    def inject_alarm(self, servo_id: int, kind: str) -> None:
        self.servo(servo_id).inject_alarm(kind)

    def clear_alarm(self, servo_id: int, kind: str | None = None) -> None:
        self.servo(servo_id).clear_alarm(kind)

    def clear_faults(self) -> None:
        """Remove every injected fault: servos back, no drops/corruption/latency, alarms cleared."""
        self.missing.clear()
        self._drop.clear()
        self._corrupt.clear()
        self.latency_s = 0.0
        for servo in self.servos:
            servo.clear_alarm()

    def _take(self, table: dict[int | None, int], servo_id: int) -> bool:
        for key in (servo_id, None):
            left = table.get(key, 0)
            if left:
                if left > 0:
                    table[key] = left - 1
                return True
        return False

    # ------------------------------------------------------------------ packets
    def handle(self, packet: pr.Packet) -> list[Reply]:
        """Apply one instruction packet and return the replies, in bus order."""
        self.packets_handled += 1
        if packet.is_status:
            return []
        replies = self._handle_p1(packet) if self.protocol == PROTOCOL_1 else self._handle_p2(packet)
        return [r for r in (self._deliver(r) for r in replies) if r is not None]

    def _deliver(self, reply: Reply) -> Reply | None:
        if self._take(self._drop, reply.servo_id):
            self.replies_dropped += 1
            return None
        data = reply.data
        if self._take(self._corrupt, reply.servo_id):
            self.replies_corrupted += 1
            buf = bytearray(data)
            buf[-1] ^= 0x01
            data = bytes(buf)
        return Reply(reply.servo_id, data, reply.delay_s + self.latency_s)

    def _status(self, servo: SimulatedServo, error: int = 0, params: bytes = b"") -> Reply:
        data = pr.encode_status(self.protocol, servo.id, servo.status_error() | error, params)
        return Reply(servo.id, data, servo.return_delay_s)

    def _answers(self, servo: SimulatedServo, instruction: int) -> bool:
        level = servo.get("status_return_level")
        if instruction == pr.PING:
            return True
        if level == STATUS_RETURN_PING_ONLY:
            return False
        return not (level == STATUS_RETURN_READ and instruction != pr.READ)

    # Protocol 1.0 ------------------------------------------------------
    def _handle_p1(self, packet: pr.Packet) -> list[Reply]:
        if not packet.valid:
            servo = self._listening(packet.id)
            return [self._status(servo, ERROR_CHECKSUM)] if servo is not None else []
        if packet.id == BROADCAST_ID:
            return self._p1_broadcast(packet)
        servo = self._listening(packet.id)
        if servo is None:
            return []
        inst, params = packet.instruction, packet.params
        error = 0
        data = b""
        if inst == pr.PING:
            pass
        elif inst == pr.READ and len(params) == 2:
            data, error = self._read(servo, params[0], params[1])
        elif inst == pr.WRITE and len(params) >= 2:
            error = self._write(servo, params[0], params[1:])
        elif inst == pr.REG_WRITE and len(params) >= 2:
            self._registered[servo.id] = (params[0], bytes(params[1:]))
        elif inst == pr.ACTION:
            error = self._action(servo)
        else:
            error = ERROR_INSTRUCTION
        if inst is None or not self._answers(servo, inst):
            return []
        return [self._status(servo, error, data)]

    def _p1_broadcast(self, packet: pr.Packet) -> list[Reply]:
        inst, params = packet.instruction, packet.params
        if inst == pr.SYNC_WRITE and len(params) >= 2:
            address, length = params[0], params[1]
            for servo_id, data in _chunks(params[2:], 1, length):
                servo = self._listening(servo_id)
                if servo is not None:
                    self._write(servo, address, data)
        elif inst == pr.BULK_READ and len(params) >= 1:
            body = params[1:]  # after the 0x00 byte: (length, id, address) per servo
            entries = range(0, len(body) - len(body) % 3, 3)
            return self._reads((body[i + 1], body[i + 2], body[i]) for i in entries)
        elif inst == pr.ACTION:
            for servo in self._present():
                self._action(servo)
        elif inst == pr.WRITE and len(params) >= 2:
            for servo in self._present():
                self._write(servo, params[0], params[1:])
        return []

    def _read(self, servo: SimulatedServo, address: int, length: int) -> tuple[bytes, int]:
        try:
            return servo.read(address, length), 0
        except AccessError as exc:
            # Zeros of the asked length with the error, so a client that indexes the data it asked
            # for (dynamixel_sdk's read2ByteTxRx does) sees the error instead of crashing.
            return bytes(min(max(length, 0), MAX_READ_REPLY)), self._error_code(exc)

    def _write(self, servo: SimulatedServo, address: int, data: bytes) -> int:
        try:
            servo.write(address, data)
            return 0
        except AccessError as exc:
            return self._error_code(exc)

    def _action(self, servo: SimulatedServo) -> int:
        pending = self._registered.pop(servo.id, None)
        if pending is None:
            return ERROR_INSTRUCTION if self.protocol == PROTOCOL_1 else P2_ERROR_INSTRUCTION
        return self._write(servo, pending[0], pending[1])

    def _error_code(self, exc: AccessError) -> int:
        if self.protocol == PROTOCOL_1:
            return ERROR_RANGE
        return _P2_ACCESS_CODES.get(exc.kind, P2_ERROR_DATA_RANGE)

    # Protocol 2.0 ------------------------------------------------------
    def _handle_p2(self, packet: pr.Packet) -> list[Reply]:
        if not packet.valid:
            servo = self._listening(packet.id)
            return [self._status(servo, P2_ERROR_CRC)] if servo is not None else []
        inst, params = packet.instruction, packet.params
        if packet.id == BROADCAST_ID:
            return self._p2_broadcast(packet)
        servo = self._listening(packet.id)
        if servo is None or inst is None:
            return []
        error = 0
        data = b""
        reboot = False
        if inst == pr.PING:
            data = servo.read(0, 2) + bytes([servo.get("firmware_version")])
        elif inst == pr.READ:
            if len(params) == 4:
                data, error = self._read(servo, _u16(params, 0), _u16(params, 2))
            else:
                error = P2_ERROR_DATA_LENGTH
        elif inst == pr.WRITE:
            if len(params) >= 3:
                error = self._write(servo, _u16(params, 0), params[2:])
            else:
                error = P2_ERROR_DATA_LENGTH
        elif inst == pr.REG_WRITE and len(params) >= 3:
            self._registered[servo.id] = (_u16(params, 0), bytes(params[2:]))
        elif inst == pr.ACTION:
            error = self._action(servo)
        elif inst == pr.REBOOT:
            reboot = True
        else:
            error = P2_ERROR_INSTRUCTION
        replies = [self._status(servo, error, data)] if self._answers(servo, inst) else []
        if reboot:
            servo.reboot()
        return replies

    def _p2_broadcast(self, packet: pr.Packet) -> list[Reply]:
        inst, params = packet.instruction, packet.params
        if inst == pr.PING:
            return [
                self._status(s, 0, s.read(0, 2) + bytes([s.get("firmware_version")]))
                for s in sorted(self._present(), key=lambda s: s.id)
            ]
        if inst == pr.SYNC_WRITE and len(params) >= 4:
            address, length = _u16(params, 0), _u16(params, 2)
            for servo_id, data in _chunks(params[4:], 1, length):
                servo = self._listening(servo_id)
                if servo is not None:
                    self._write(servo, address, data)
        elif inst == pr.SYNC_READ and len(params) >= 4:
            address, length = _u16(params, 0), _u16(params, 2)
            return self._reads((servo_id, address, length) for servo_id in params[4:])
        elif inst == pr.BULK_READ:
            entries = [
                (params[i], _u16(params, i + 1), _u16(params, i + 3)) for i in range(0, len(params) - 4, 5)
            ]
            return self._reads(entries)
        elif inst == pr.BULK_WRITE:
            i = 0
            while i + 5 <= len(params):
                servo_id, address, length = params[i], _u16(params, i + 1), _u16(params, i + 3)
                data = params[i + 5 : i + 5 + length]
                servo = self._listening(servo_id)
                if servo is not None and len(data) == length:
                    self._write(servo, address, data)
                i += 5 + length
        elif inst == pr.ACTION:
            for servo in self._present():
                self._action(servo)
        elif inst == pr.WRITE and len(params) >= 3:
            for servo in self._present():
                self._write(servo, _u16(params, 0), params[2:])
        return []

    def _reads(self, entries: Iterable[tuple[int, int, int]]) -> list[Reply]:
        """One status packet per listed (id, address, length), in the listed order: the SDK collects
        them in that order. An ID listed twice answers once, as the e-manual says of BULK READ."""
        replies = []
        seen: set[int] = set()
        for servo_id, address, length in entries:
            if servo_id in seen:
                continue
            seen.add(servo_id)
            servo = self._listening(servo_id)
            if servo is not None:
                data, error = self._read(servo, address, length)
                replies.append(self._status(servo, error, data))
        return replies


def _u16(data: bytes, offset: int) -> int:
    return data[offset] | (data[offset + 1] << 8)


def _chunks(body: bytes, id_size: int, length: int) -> list[tuple[int, bytes]]:
    step = id_size + length
    if length <= 0:
        return []
    return [(body[i], bytes(body[i + id_size : i + step])) for i in range(0, len(body) - step + 1, step)]


def _arm_config(config: Any) -> Any:
    """An ``ArmConfig`` from a path, a mapping or an ``ArmConfig``."""
    if hasattr(config, "joints") and hasattr(config, "bus"):
        return config
    if isinstance(config, Mapping):
        return load_arm_config(dict(config))
    return load_arm_config(config)
