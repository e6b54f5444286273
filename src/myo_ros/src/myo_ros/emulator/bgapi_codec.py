"""The dongle's side of BGAPI: host commands in, responses and events out.

Host commands are framed [0x00 | len_hi, len_lo, class, id, payload]; the dongle answers each with
a response of the same class and id and reports asynchronous things as events (type 0x80).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

RESPONSE, EVENT = 0x00, 0x80

# Results the dongle sends (Bluegiga error codes).
SUCCESS = 0x0000
WRONG_STATE = 0x0181  # "device in wrong state": e.g. end_procedure with nothing running
NOT_CONNECTED = 0x0186
UNKNOWN_COMMAND = 0x0182  # not a command this stand-in implements
INVALID_HANDLE = 0x0401
LOCAL_HOST_TERMINATED = 0x0216
SUPERVISION_TIMEOUT = 0x0208

ATTRIBUTE_READ, ATTRIBUTE_NOTIFY, ATTRIBUTE_INDICATE = 0, 1, 2


@dataclass(frozen=True)
class HostCommand:
    cls: int
    cmd: int
    payload: bytes


class CommandReader:
    """Host bytes -> commands. Anything that is not a command header is skipped and counted."""

    def __init__(self) -> None:
        self._pending = b""
        self.skipped = 0

    def feed(self, data: bytes) -> list[HostCommand]:
        pending = self._pending + data
        commands = []
        offset = 0
        while len(pending) - offset >= 4:
            kind = pending[offset]
            if kind & 0xF8:  # only 0x00-0x07 start a BLE command
                self.skipped += 1
                offset += 1
                continue
            size = (kind & 0x07) * 256 + pending[offset + 1]
            end = offset + 4 + size
            if end > len(pending):
                break
            commands.append(HostCommand(pending[offset + 2], pending[offset + 3], pending[offset + 4:end]))
            offset = end
        self._pending = pending[offset:]
        return commands


def _packet(kind: int, cls: int, cmd: int, body: bytes) -> bytes:
    return struct.pack(">BBBB", kind | (len(body) >> 8), len(body) & 0xFF, cls, cmd) + body


def response(cls: int, cmd: int, body: bytes = b"") -> bytes:
    return _packet(RESPONSE, cls, cmd, body)


def event(cls: int, cmd: int, body: bytes) -> bytes:
    return _packet(EVENT, cls, cmd, body)


def result_response(cls: int, cmd: int, result: int) -> bytes:
    return response(cls, cmd, struct.pack("<H", result))


def connection_result_response(cls: int, cmd: int, connection: int, result: int) -> bytes:
    return response(cls, cmd, struct.pack("<BH", connection, result))


def scan_response_event(rssi: int, sender: bytes, advertising: bytes, packet_type: int = 0,
                        address_type: int = 0, bond: int = 0xFF) -> bytes:
    head = struct.pack("<bB", rssi, packet_type) + sender + struct.pack("<BBB", address_type, bond,
                                                                        len(advertising))
    return event(6, 0, head + advertising)


def connect_direct_response(result: int, connection: int) -> bytes:
    return response(6, 3, struct.pack("<HB", result, connection))


def connection_status_event(connection: int, flags: int, address: bytes, interval: int, timeout: int,
                            latency: int) -> bytes:
    return event(3, 0, struct.pack("<BB", connection, flags) + address
                 + struct.pack("<BHHHB", 0, interval, timeout, latency, 0xFF))


def disconnected_event(connection: int, reason: int) -> bytes:
    return event(3, 4, struct.pack("<BH", connection, reason))


def attribute_value_event(connection: int, handle: int, kind: int, value: bytes) -> bytes:
    return event(4, 5, struct.pack("<BHBB", connection, handle, kind, len(value)) + value)


def procedure_completed_event(connection: int, result: int, handle: int) -> bytes:
    return event(4, 1, struct.pack("<BHH", connection, result, handle))
