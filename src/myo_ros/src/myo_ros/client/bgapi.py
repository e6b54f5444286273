"""BGAPI framing (the BLED112's serial protocol) and the few commands and events a Myo needs.

A packet is a 4-byte header (type, payload length, class, id) and the payload; the low 3 bits of the
type byte extend the length. Type 0x00 is a BLE command or its response, 0x80 a BLE event (0x08/0x88
are Wi-Fi modules'). Multi-byte fields are little-endian. Nothing the Myo sends needs more than 255
payload bytes, so a type byte with length bits set is not a packet for this client.

The byte stream carries no checksum, so the framer's only defence against garbage is the header: a
byte that cannot start a packet is skipped, and a header whose class/id/length is not one the dongle
sends is dropped and the search restarts one byte later. Both are counted, never silently lost.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

COMMAND = 0x00
EVENT = 0x80
TYPES = (0x00, 0x80)  # BLE; the Wi-Fi types 0x08/0x88 never come from a BLED112
HEADER = 4
# The BLED112 never sends more than this payload in one packet (an attribute value is at most 255).
MAX_PAYLOAD = 2047

# (class, id) of what the client uses.
CONNECTION_DISCONNECT = (3, 0)
CONNECTION_STATUS = (3, 0)  # event
CONNECTION_DISCONNECTED = (3, 4)  # event
ATTCLIENT_PROCEDURE_COMPLETED = (4, 1)  # event
ATTCLIENT_READ_BY_HANDLE = (4, 4)
ATTCLIENT_ATTRIBUTE_WRITE = (4, 5)
ATTCLIENT_ATTRIBUTE_VALUE = (4, 5)  # event
GAP_SCAN_RESPONSE = (6, 0)  # event
GAP_DISCOVER = (6, 2)
GAP_CONNECT_DIRECT = (6, 3)
GAP_END_PROCEDURE = (6, 4)

# Payload sizes (smallest, largest) of each response/event the client decodes. A header outside
# these is not a packet for this client: it is judged as soon as its 4 bytes are in, so garbage
# claiming a long payload cannot hold up the real packets behind it.
PAYLOAD_SIZES = {
    (COMMAND, 3, 0): (3, 3), (COMMAND, 4, 4): (3, 3), (COMMAND, 4, 5): (3, 3), (COMMAND, 6, 2): (2, 2),
    (COMMAND, 6, 3): (3, 3), (COMMAND, 6, 4): (2, 2),
    (EVENT, 3, 0): (16, 16), (EVENT, 3, 4): (3, 3), (EVENT, 4, 1): (5, 5), (EVENT, 4, 5): (5, 255),
    (EVENT, 6, 0): (11, 11 + 31),  # advertising data is at most 31 bytes
}
DISCOVER_GENERIC = 1


@dataclass(frozen=True)
class Packet:
    kind: int  # COMMAND (a response, when received) or EVENT
    cls: int
    cmd: int
    payload: bytes

    @property
    def key(self) -> tuple[int, int]:
        return self.cls, self.cmd

    def __str__(self) -> str:
        kind = "event" if self.kind & 0x80 else "response"
        return f"{kind} ({self.cls},{self.cmd}) [{self.payload.hex(' ')}]"


def command(cls: int, cmd: int, payload: bytes = b"") -> bytes:
    if len(payload) > MAX_PAYLOAD:
        raise ValueError(f"BGAPI payload of {len(payload)} bytes is too long")
    return bytes([COMMAND | (len(payload) >> 8), len(payload) & 0xFF, cls, cmd]) + payload


class Framer:
    """Splits the dongle's byte stream into packets, resynchronising after garbage."""

    def __init__(self) -> None:
        self._buffer = bytearray()
        self.packets = 0
        self.skipped_bytes = 0  # bytes that could not start a packet
        self.malformed = 0  # framed packets with an impossible class, id or length

    def feed(self, data: bytes) -> list[Packet]:
        self._buffer.extend(data)
        out: list[Packet] = []
        buf = self._buffer
        while True:
            start = 0
            while start < len(buf) and buf[start] not in TYPES:
                start += 1
            if start:
                self.skipped_bytes += start
                del buf[:start]
            if len(buf) < HEADER:
                return out
            length = buf[1]
            kind = buf[0] & 0x80
            sizes = PAYLOAD_SIZES.get((kind, buf[2], buf[3]))
            if sizes is None or not sizes[0] <= length <= sizes[1]:
                # Not a packet the dongle sends to this client: most likely a garbage byte that
                # looked like a type byte. Drop one byte and look again.
                self.malformed += 1
                self.skipped_bytes += 1
                del buf[:1]
                continue
            if len(buf) < HEADER + length:
                return out
            out.append(Packet(kind, buf[2], buf[3], bytes(buf[HEADER:HEADER + length])))
            self.packets += 1
            del buf[:HEADER + length]

    def reset(self) -> None:
        self._buffer.clear()


# --- commands -------------------------------------------------------------------------------------

def gap_end_procedure() -> bytes:
    return command(*GAP_END_PROCEDURE)


def connection_disconnect(connection: int) -> bytes:
    return command(*CONNECTION_DISCONNECT, struct.pack("<B", connection))


def gap_discover(mode: int = DISCOVER_GENERIC) -> bytes:
    return command(*GAP_DISCOVER, struct.pack("<B", mode))


def gap_connect_direct(address: bytes, address_type: int = 0, interval_min: int = 6, interval_max: int = 6,
                       timeout: int = 64, latency: int = 0) -> bytes:
    """Interval in 1.25 ms units (6 = 7.5 ms, the shortest: 200 Hz EMG needs it), timeout in 10 ms units."""
    if len(address) != 6:
        raise ValueError("a Bluetooth address has 6 bytes")
    return command(*GAP_CONNECT_DIRECT, struct.pack("<6sBHHHH", address, address_type, interval_min,
                                                    interval_max, timeout, latency))


def read_by_handle(connection: int, handle: int) -> bytes:
    return command(*ATTCLIENT_READ_BY_HANDLE, struct.pack("<BH", connection, handle))


def attribute_write(connection: int, handle: int, value: bytes) -> bytes:
    if len(value) > 255:
        raise ValueError("an attribute value has at most 255 bytes")
    return command(*ATTCLIENT_ATTRIBUTE_WRITE, struct.pack("<BHB", connection, handle, len(value)) + value)


# --- responses and events -------------------------------------------------------------------------

def result_of(response: Packet) -> int:
    """The u16 result of a response: at offset 0, or after the connection byte for connection commands."""
    with_connection = (CONNECTION_DISCONNECT, ATTCLIENT_READ_BY_HANDLE, ATTCLIENT_ATTRIBUTE_WRITE)
    offset = 1 if response.key in with_connection else 0
    return struct.unpack_from("<H", response.payload, offset)[0]


@dataclass(frozen=True)
class ScanResponse:
    rssi: int
    packet_type: int
    sender: bytes  # as sent: least significant byte first
    address_type: int
    bond: int
    data: bytes

    @property
    def address_text(self) -> str:
        return ":".join(f"{b:02X}" for b in reversed(self.sender))


def scan_response(event: Packet) -> ScanResponse:
    rssi, packet_type, sender, address_type, bond, length = struct.unpack_from("<bB6sBBB", event.payload)
    return ScanResponse(rssi, packet_type, sender, address_type, bond, event.payload[11:11 + length])


@dataclass(frozen=True)
class ConnectionStatus:
    connection: int
    flags: int
    address: bytes
    interval: int

    @property
    def connected(self) -> bool:
        return bool(self.flags & 0x01)


def connection_status(event: Packet) -> ConnectionStatus:
    connection, flags, address, _, interval = struct.unpack_from("<BB6sBH", event.payload)
    return ConnectionStatus(connection, flags, address, interval)


@dataclass(frozen=True)
class AttributeValue:
    connection: int
    handle: int
    type: int
    value: bytes


def attribute_value(event: Packet) -> AttributeValue:
    connection, handle, kind, length = struct.unpack_from("<BHBB", event.payload)
    return AttributeValue(connection, handle, kind, event.payload[5:5 + length])


def procedure_completed(event: Packet) -> tuple[int, int, int]:
    """(connection, result, characteristic handle)."""
    return struct.unpack_from("<BHH", event.payload)


def disconnected_reason(event: Packet) -> tuple[int, int]:
    """(connection, reason) of a connection_disconnected event."""
    return struct.unpack_from("<BH", event.payload)


def advertised_uuids(data: bytes) -> list[bytes]:
    """The 128-bit service UUIDs in advertising data (AD types 0x06 and 0x07), as sent (LSB first)."""
    out = []
    i = 0
    while i < len(data):
        length = data[i]
        if length == 0 or i + 1 + length > len(data):
            break
        ad_type = data[i + 1]
        body = data[i + 2:i + 1 + length]
        if ad_type in (0x06, 0x07):
            out.extend(body[j:j + 16] for j in range(0, len(body) - 15, 16))
        i += 1 + length
    return out
