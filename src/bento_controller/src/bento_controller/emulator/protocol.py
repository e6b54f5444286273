"""Dynamixel Protocol 1.0 and 2.0 packet codec and a resynchronizing stream parser.

The driver speaks to the bus through ``dynamixel_sdk``; this codec is what the servo-bus emulator
uses to understand the SDK's instruction packets and to build the status packets the SDK expects,
byte for byte (checksum on 1.0; CRC-16 and byte stuffing on 2.0).

Protocol 1.0: ``FF FF ID LEN INST|ERR P... CHK`` with LEN = len(P) + 2 and CHK = ~(ID+LEN+INST+P) & FF.
Protocol 2.0: ``FF FF FD 00 ID LEN_L LEN_H INST [ERR] P... CRC_L CRC_H`` with LEN counting INST,
ERR, the stuffed parameters and the CRC; status packets have INST = 0x55.
"""

from __future__ import annotations

from dataclasses import dataclass

from bento_controller.control_table import PROTOCOL_1, PROTOCOL_2, normalize_protocol

# Instructions (the same codes on both protocols where both have them).
PING = 0x01
READ = 0x02
WRITE = 0x03
REG_WRITE = 0x04
ACTION = 0x05
FACTORY_RESET = 0x06
REBOOT = 0x08
STATUS = 0x55  # Protocol 2.0 status packet "instruction"
SYNC_READ = 0x82
SYNC_WRITE = 0x83
BULK_READ = 0x92
BULK_WRITE = 0x93

P1_HEADER = b"\xff\xff"
P2_HEADER = b"\xff\xff\xfd\x00"
P1_MAX_LENGTH = 250  # the SDK rejects longer status packets
P2_MAX_LENGTH = 1024  # longest LEN the parser accepts before treating the header as garbage
P1_MAX_PACKET_ID = 0xFE  # 0xFE = broadcast; 0xFF cannot be an ID (it would look like a header)
P2_MAX_PACKET_ID = 0xFE


class PacketError(ValueError):
    """A byte string is not one well-formed Dynamixel packet."""


@dataclass(frozen=True)
class Packet:
    """One decoded packet.

    ``instruction`` is set for instruction packets and ``error`` for status packets (on 2.0 the
    status instruction 0x55 is implied by ``error`` being set). ``params`` are unstuffed.
    ``valid`` is False when the header and length were sound but the checksum/CRC was not: the
    packet is still returned so a servo can answer with its checksum/CRC error.
    """

    protocol: float
    id: int
    params: bytes
    instruction: int | None = None
    error: int | None = None
    valid: bool = True
    size: int = 0  # bytes the packet took on the wire, stuffing included

    @property
    def is_status(self) -> bool:
        return self.error is not None


def p1_checksum(body: bytes) -> int:
    """Protocol 1.0 checksum of ID..last parameter."""
    return (~sum(body)) & 0xFF


def _crc_table() -> list[int]:
    table = []
    for i in range(256):
        crc = i << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x8005) if crc & 0x8000 else (crc << 1)
        table.append(crc & 0xFFFF)
    return table


_CRC_TABLE = _crc_table()


def crc16(data: bytes, crc: int = 0) -> int:
    """CRC-16/BUYPASS (poly 0x8005, init 0, not reflected): the Protocol 2.0 packet CRC."""
    for byte in data:
        crc = ((crc << 8) ^ _CRC_TABLE[((crc >> 8) ^ byte) & 0xFF]) & 0xFFFF
    return crc


def _stuff(head: bytes, payload: bytes) -> bytes:
    """Insert FD after every FF FF FD of the payload, looking back into ``head`` like the SDK does."""
    out = bytearray()
    prev2, prev1 = head[-2], head[-1]
    for byte in payload:
        out.append(byte)
        if byte == 0xFD and prev1 == 0xFF and prev2 == 0xFF:
            out.append(0xFD)
        prev2, prev1 = prev1, byte
    return bytes(out)


def _unstuff(head: bytes, payload: bytes) -> bytes:
    out = bytearray()
    prev2, prev1 = head[-2], head[-1]
    i = 0
    n = len(payload)
    while i < n:
        byte = payload[i]
        out.append(byte)
        if byte == 0xFD and prev1 == 0xFF and prev2 == 0xFF and i + 1 < n and payload[i + 1] == 0xFD:
            i += 1  # drop the stuffed FD
        prev2, prev1 = prev1, byte
        i += 1
    return bytes(out)


def _encode_p1(packet_id: int, code: int, params: bytes) -> bytes:
    if not 0 <= packet_id <= P1_MAX_PACKET_ID:
        raise PacketError(f"Protocol 1.0 ID {packet_id} is outside 0-254")
    length = len(params) + 2
    if length > 255:
        raise PacketError(f"Protocol 1.0 packet of {len(params)} parameters is too long")
    body = bytes([packet_id, length, code]) + bytes(params)
    return P1_HEADER + body + bytes([p1_checksum(body)])


def _encode_p2(packet_id: int, code_and_error: bytes, params: bytes) -> bytes:
    if not 0 <= packet_id <= P2_MAX_PACKET_ID:
        raise PacketError(f"Protocol 2.0 ID {packet_id} is outside 0-254")
    # The stuffing look-back starts at the two length bytes, which are only known afterwards;
    # they can only read FF FF for a 64 KiB packet, so stuff with a neutral look-back first.
    payload = _stuff(b"\x00\x00", code_and_error + bytes(params))
    length = len(payload) + 2
    head = P2_HEADER + bytes([packet_id, length & 0xFF, length >> 8])
    frame = head + payload
    crc = crc16(frame)
    return frame + bytes([crc & 0xFF, crc >> 8])


def encode_instruction(protocol: object, packet_id: int, instruction: int, params: bytes = b"") -> bytes:
    """An instruction packet as the SDK would send it."""
    if normalize_protocol(protocol) == PROTOCOL_1:
        return _encode_p1(packet_id, instruction, params)
    return _encode_p2(packet_id, bytes([instruction]), params)


def encode_status(protocol: object, packet_id: int, error: int, params: bytes = b"") -> bytes:
    """A status packet as a servo would send it."""
    if normalize_protocol(protocol) == PROTOCOL_1:
        return _encode_p1(packet_id, error & 0xFF, params)
    return _encode_p2(packet_id, bytes([STATUS, error & 0xFF]), params)


def decode_packet(protocol: object, data: bytes, status: bool = False) -> Packet:
    """Decode exactly one packet; PacketError if ``data`` is anything else or fails its check."""
    parser = PacketParser(protocol, status=status)
    packets = parser.feed(data)
    if len(packets) != 1 or parser.pending or parser.discarded or not packets[0].valid:
        raise PacketError(f"not one valid Protocol {parser.protocol:.1f} packet: {bytes(data).hex()}")
    return packets[0]


class PacketParser:
    """Incremental parser: feed it bytes as they arrive, get complete packets out.

    Garbage between packets is skipped; a packet whose checksum/CRC fails is returned with
    ``valid=False`` and parsing resumes one byte after its header, so a good packet hidden behind
    a corrupted or truncated one is still found. ``discarded`` counts skipped bytes and
    ``corrupt`` the packets that failed their check.
    """

    def __init__(self, protocol: object, status: bool = False):
        self.protocol = normalize_protocol(protocol)
        self.status = status
        self._buf = bytearray()
        self.discarded = 0
        self.corrupt = 0

    @property
    def pending(self) -> int:
        """Bytes held while waiting for the rest of a packet."""
        return len(self._buf)

    def clear(self) -> None:
        self._buf.clear()

    def resync(self) -> list[Packet]:
        """Give up on the held bytes as a packet start and rescan them.

        A garbage byte pair can look like a Protocol 1.0 header with a long LEN, which would hold
        the real packet behind it until LEN bytes arrive; a sender waiting for a reply never sends
        them. Call this when held bytes have stalled (the emulator does after an idle gap).
        """
        out: list[Packet] = []
        while self._buf:
            self._skip(1)
            out += self.feed(b"")
        return out

    def feed(self, data: bytes) -> list[Packet]:
        self._buf.extend(data)
        out: list[Packet] = []
        while True:
            packet = self._next_p1() if self.protocol == PROTOCOL_1 else self._next_p2()
            if packet is None:
                return out
            out.append(packet)

    def _skip(self, n: int) -> None:
        del self._buf[:n]
        self.discarded += n

    def _seek(self, header: bytes) -> bool:
        """Drop bytes up to the next header (keeping a possible partial header at the end)."""
        idx = self._buf.find(header)
        if idx < 0:
            keep = 0
            for k in range(len(header) - 1, 0, -1):
                if self._buf.endswith(header[:k]):
                    keep = k
                    break
            self._skip(len(self._buf) - keep)
            return False
        if idx:
            self._skip(idx)
        return True

    def _consume(self, total: int, valid: bool) -> None:
        """A valid frame leaves the buffer whole; after a corrupt one the scan resumes one byte on,
        since its length byte may be the corrupted one and the next header may lie inside it."""
        if valid:
            del self._buf[:total]
        else:
            self.corrupt += 1
            self._skip(1)

    def _next_p1(self) -> Packet | None:
        buf = self._buf
        while True:
            if not self._seek(P1_HEADER) or len(buf) < 4:
                return None
            packet_id, length = buf[2], buf[3]
            if packet_id == 0xFF or length < 2 or (self.status and length > P1_MAX_LENGTH):
                self._skip(1)
                continue
            frame = self._arrived(length + 4)
            if frame is None:
                return None
            code = frame[4]
            params = frame[5:-1]
            valid = p1_checksum(frame[2:-1]) == frame[-1]
            if self.status and code > 0x7F:
                self._skip(1)
                continue
            self._consume(len(frame), valid)
            return self._packet(PROTOCOL_1, packet_id, code, params, valid, len(frame))

    def _next_p2(self) -> Packet | None:
        buf = self._buf
        while True:
            if not self._seek(P2_HEADER[:3]) or len(buf) < 7:
                return None
            if buf[3] != 0x00:
                self._skip(1)
                continue
            packet_id = buf[4]
            length = buf[5] | (buf[6] << 8)
            minimum = 4 if self.status else 3
            if packet_id == 0xFF or length < minimum or length > P2_MAX_LENGTH:
                self._skip(1)
                continue
            frame = self._arrived(length + 7)
            if frame is None:
                return None
            if self.status and frame[7] != STATUS:
                self._skip(1)
                continue
            valid = crc16(frame[:-2]) == (frame[-2] | (frame[-1] << 8))
            payload = _unstuff(frame[5:7], frame[7:-2])
            self._consume(len(frame), valid)
            code_at = 1 if self.status else 0  # a status packet's code is its error byte, after 0x55
            return self._packet(PROTOCOL_2, packet_id, payload[code_at], payload[code_at + 1 :], valid,
                                len(frame))

    def _arrived(self, total: int) -> bytes | None:
        """The packet's ``total`` bytes once all of them have arrived, else None (wait for more)."""
        return bytes(self._buf[:total]) if len(self._buf) >= total else None

    def _packet(self, protocol: float, packet_id: int, code: int, params: bytes, valid: bool,
                size: int) -> Packet:
        """``code`` is the error byte of a status packet, else the instruction."""
        if self.status:
            return Packet(protocol, packet_id, params, error=code, valid=valid, size=size)
        return Packet(protocol, packet_id, params, instruction=code, valid=valid, size=size)


def wire_bytes(protocol: object, n_params: int, status: bool = False) -> int:
    """Bytes on the wire of a packet with ``n_params`` (unstuffed) parameters."""
    if normalize_protocol(protocol) == PROTOCOL_1:
        return 6 + n_params
    return (11 if status else 10) + n_params


__all__ = [
    "ACTION",
    "BULK_READ",
    "BULK_WRITE",
    "FACTORY_RESET",
    "PING",
    "PROTOCOL_1",
    "PROTOCOL_2",
    "READ",
    "REBOOT",
    "REG_WRITE",
    "STATUS",
    "SYNC_READ",
    "SYNC_WRITE",
    "WRITE",
    "Packet",
    "PacketError",
    "PacketParser",
    "crc16",
    "decode_packet",
    "encode_instruction",
    "encode_status",
    "p1_checksum",
    "wire_bytes",
]
