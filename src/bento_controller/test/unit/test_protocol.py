"""Packet codec against the e-manual example packets, byte for byte, and the stream parser."""

from __future__ import annotations

import random

import pytest

from bento_controller.emulator import protocol as pr


def h(text: str) -> bytes:
    return bytes.fromhex(text)


# Protocol 1.0 e-manual examples.
def test_p1_ping_example():
    assert pr.encode_instruction(1.0, 1, pr.PING) == h("FF FF 01 02 01 FB")
    assert pr.encode_status(1.0, 1, 0) == h("FF FF 01 02 00 FC")


def test_p1_read_temperature_example():
    assert pr.encode_instruction(1.0, 1, pr.READ, bytes([0x2B, 0x01])) == h("FF FF 01 04 02 2B 01 CC")
    assert pr.encode_status(1.0, 1, 0, bytes([0x20])) == h("FF FF 01 03 00 20 DB")
    status = pr.decode_packet(1.0, h("FF FF 01 03 00 20 DB"), status=True)
    assert (status.id, status.error, status.params) == (1, 0, b"\x20")


def test_p1_sync_write_and_bulk_read_lengths():
    params = bytes([30, 4]) + bytes([1, 0x00, 0x08, 0x64, 0x00]) + bytes([2, 0xFF, 0x03, 0x01, 0x00])
    pkt = pr.encode_instruction(1.0, 0xFE, pr.SYNC_WRITE, params)
    assert pkt[3] == (4 + 1) * 2 + 4  # LEN = (L+1)*N + 4
    bulk = pr.encode_instruction(1.0, 0xFE, pr.BULK_READ, bytes([0, 10, 1, 34, 10, 2, 34]))
    assert bulk[3] == 3 * 2 + 3  # LEN = 3N + 3
    decoded = pr.decode_packet(1.0, bulk)
    assert decoded.instruction == pr.BULK_READ and decoded.id == 0xFE


# Protocol 2.0 e-manual examples.
@pytest.mark.parametrize(
    ("packet_id", "instruction", "params", "wire"),
    [
        (1, pr.PING, "", "FF FF FD 00 01 03 00 01 19 4E"),
        (0xFE, pr.PING, "", "FF FF FD 00 FE 03 00 01 31 42"),
        (1, pr.READ, "84 00 04 00", "FF FF FD 00 01 07 00 02 84 00 04 00 1D 15"),
        (1, pr.WRITE, "74 00 00 02 00 00", "FF FF FD 00 01 09 00 03 74 00 00 02 00 00 CA 89"),
        (1, pr.REBOOT, "", "FF FF FD 00 01 03 00 08 2F 4E"),
    ],
)
def test_p2_instruction_examples(packet_id, instruction, params, wire):
    assert pr.encode_instruction(2.0, packet_id, instruction, h(params)) == h(wire)
    decoded = pr.decode_packet(2.0, h(wire))
    assert (decoded.id, decoded.instruction, decoded.params) == (packet_id, instruction, h(params))


def test_p2_status_examples():
    assert pr.encode_status(2.0, 1, 0, h("06 04 26")) == h("FF FF FD 00 01 07 00 55 00 06 04 26 65 5D")
    assert pr.encode_status(2.0, 1, 0) == h("FF FF FD 00 01 04 00 55 00 A1 0C")
    status = pr.decode_packet(2.0, h("FF FF FD 00 01 07 00 55 00 06 04 26 65 5D"), status=True)
    assert (status.id, status.error, status.params) == (1, 0, h("06 04 26"))


def test_crc16_matches_the_sdk_table():
    from dynamixel_sdk import Protocol2PacketHandler

    sdk = Protocol2PacketHandler()
    rng = random.Random(3)
    for _ in range(50):
        data = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 60)))
        assert pr.crc16(data) == sdk.updateCRC(0, list(data), len(data))


def test_p2_byte_stuffing():
    # Writing 0x00FDFFFF to address 116: the parameters hold FF FF FD, so one FD is stuffed.
    params = h("74 00 FF FF FD 00")
    pkt = pr.encode_instruction(2.0, 1, pr.WRITE, params)
    assert pkt[7:-2] == h("03 74 00 FF FF FD FD 00")
    assert pkt[5] | (pkt[6] << 8) == len(params) + 3 + 1
    assert pr.decode_packet(2.0, pkt).params == params
    status = pr.encode_status(2.0, 3, 0, h("FF FF FD 01"))
    assert pr.decode_packet(2.0, status, status=True).params == h("FF FF FD 01")


def test_p2_stuffing_matches_the_sdk():
    from dynamixel_sdk import Protocol2PacketHandler

    sdk = Protocol2PacketHandler()
    rng = random.Random(5)
    for _ in range(100):
        params = bytes(rng.choice([0xFF, 0xFD, 0x00, rng.randrange(256)]) for _ in range(rng.randrange(12)))
        ours = pr.encode_instruction(2.0, 7, pr.WRITE, params)
        raw = [0xFF, 0xFF, 0xFD, 0x00, 7, (len(params) + 3) & 0xFF, 0, pr.WRITE, *params, 0, 0]
        raw += [0] * 16
        stuffed = sdk.addStuffing(raw)
        total = stuffed[5] + (stuffed[6] << 8) + 7
        crc = sdk.updateCRC(0, stuffed, total - 2)
        stuffed[total - 2], stuffed[total - 1] = crc & 0xFF, crc >> 8
        assert ours == bytes(stuffed[:total])


@pytest.mark.parametrize("protocol", [1.0, 2.0])
def test_parser_resynchronizes_on_garbage_and_split_reads(protocol):
    a = pr.encode_instruction(protocol, 1, pr.READ, b"\x24\x02" if protocol == 1.0 else b"\x84\x00\x04\x00")
    b = pr.encode_instruction(protocol, 2, pr.PING)
    stream = b"\x00\x13\xff" + a + b"\xff\xff\xfd" + b + b"\xff"
    parser = pr.PacketParser(protocol)
    got = []
    for i in range(len(stream)):
        got += parser.feed(stream[i : i + 1])
    # On 1.0 the stray FF FF FD reads as a header with LEN 255 that holds the ping: an idle resync frees it.
    got += parser.resync()
    assert [(p.id, p.instruction, p.valid) for p in got] == [(1, pr.READ, True), (2, pr.PING, True)]
    assert parser.discarded > 0


@pytest.mark.parametrize("protocol", [1.0, 2.0])
def test_parser_flags_corrupt_packet_and_finds_the_next(protocol):
    good = pr.encode_status(protocol, 4, 0, b"\x01\x02\x03")
    bad = bytearray(pr.encode_status(protocol, 3, 0, b"\x01\x02\x03"))
    bad[-2] ^= 0x40
    parser = pr.PacketParser(protocol, status=True)
    got = parser.feed(bytes(bad) + good)
    assert [(p.id, p.valid) for p in got] == [(3, False), (4, True)]
    assert parser.corrupt == 1
    assert got[1].params == b"\x01\x02\x03"


@pytest.mark.parametrize("protocol", [1.0, 2.0])
def test_parser_survives_a_truncated_packet(protocol):
    truncated = pr.encode_instruction(protocol, 1, pr.PING)[:-2]
    good = pr.encode_instruction(protocol, 2, pr.PING)
    parser = pr.PacketParser(protocol)
    got = parser.feed(truncated + good + good)
    assert [p.id for p in got if p.valid][-1] == 2
    assert parser.pending == 0


def test_decode_rejects_garbage_and_bad_ids():
    with pytest.raises(pr.PacketError):
        pr.decode_packet(1.0, h("FF FF 01 02 01 FA"))
    with pytest.raises(pr.PacketError):
        pr.decode_packet(2.0, h("FF FF FD 00 01 03 00 01 19"))
    with pytest.raises(pr.PacketError):
        pr.encode_instruction(1.0, 0xFF, pr.PING)
    assert pr.wire_bytes(1.0, 10, status=True) == 16
    assert pr.wire_bytes(2.0, 25, status=True) == 36
