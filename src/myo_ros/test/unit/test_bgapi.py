"""The client's BGAPI codec: framing, resynchronisation, and the real scan response of a Myo."""

from __future__ import annotations

import struct

from myo_ros.client import bgapi, myohw
from myo_ros.client.myo import is_myo, parse_address

# A Myo's scan response as printed by myo-raw (reference: sensor-protocols.md A.2).
REAL_SCAN_RESPONSE = bytes.fromhex(
    "80 2a 06 00 c7 00 12 c4 16 9a 3a fa 00 ff 1f 09 08 4d 79 6f 00 00 00 00 00"
    " 02 01 06 11 06 42 48 12 4a 7f 2c 48 47 b9 de 04 a9 01 00 06 d5")


def test_the_real_scan_response_is_a_myo_with_its_rssi_and_address():
    framer = bgapi.Framer()
    (packet,) = framer.feed(REAL_SCAN_RESPONSE)
    assert (packet.kind, packet.key) == (bgapi.EVENT, bgapi.GAP_SCAN_RESPONSE)
    scan = bgapi.scan_response(packet)
    assert scan.rssi == -57
    assert scan.sender == bytes.fromhex("12c4169a3afa")
    assert scan.address_text == "FA:3A:9A:16:C4:12"
    assert scan.bond == 0xFF and len(scan.data) == 31
    assert bgapi.advertised_uuids(scan.data) == [myohw.SERVICE_UUID]
    assert is_myo(scan)


def test_another_device_is_not_a_myo():
    other = bgapi.ScanResponse(-70, 0, bytes(6), 0, 0xFF, b"\x02\x01\x06\x05\x09Tag0")
    assert not is_myo(other)


def test_packets_split_across_reads_are_reassembled():
    framer = bgapi.Framer()
    stream = REAL_SCAN_RESPONSE * 3
    packets = []
    for i in range(0, len(stream), 5):
        packets += framer.feed(stream[i:i + 5])
    assert len(packets) == 3 and framer.skipped_bytes == 0


def test_garbage_between_packets_is_skipped_and_counted():
    framer = bgapi.Framer()
    # 0x80 and 0x00 can start a packet: garbage that looks like a header must not swallow data.
    garbage = bytes([0x13, 0x80, 0x77, 0x99, 0x42, 0x00, 0xFF])
    packets = framer.feed(garbage + REAL_SCAN_RESPONSE + garbage + REAL_SCAN_RESPONSE)
    assert len(packets) == 2
    assert all(p == packets[0] for p in packets)
    assert framer.skipped_bytes == 2 * len(garbage)
    assert framer.malformed >= 2


def test_a_truncated_event_of_a_known_kind_is_malformed_not_decoded():
    framer = bgapi.Framer()
    short = bytes([0x80, 2, 4, 5, 0, 0x2B])  # attribute_value needs at least 5 payload bytes
    packets = framer.feed(short + REAL_SCAN_RESPONSE)
    assert [p.key for p in packets] == [bgapi.GAP_SCAN_RESPONSE]
    assert framer.malformed >= 1


def test_command_layouts():
    assert bgapi.gap_end_procedure() == bytes([0, 0, 6, 4])
    assert bgapi.connection_disconnect(2) == bytes([0, 1, 3, 0, 2])
    assert bgapi.gap_discover() == bytes([0, 1, 6, 2, 1])
    address = parse_address("FA:3A:9A:16:C4:12")
    assert address == bytes.fromhex("12c4169a3afa")
    connect = bgapi.gap_connect_direct(address)
    assert connect[:4] == bytes([0, 15, 6, 3])
    assert struct.unpack("<6sBHHHH", connect[4:]) == (address, 0, 6, 6, 64, 0)
    assert bgapi.read_by_handle(0, 0x17) == bytes([0, 3, 4, 4, 0, 0x17, 0])
    assert bgapi.attribute_write(0, 0x19, b"\x01\x03\x03\x01\x00") == bytes(
        [0, 9, 4, 5, 0, 0x19, 0, 5, 1, 3, 3, 1, 0])


def test_results_of_responses():
    assert bgapi.result_of(bgapi.Packet(0, 6, 4, b"\x81\x01")) == 0x0181
    assert bgapi.result_of(bgapi.Packet(0, 4, 5, b"\x00\x00\x00")) == 0
    assert bgapi.result_of(bgapi.Packet(0, 3, 0, b"\x01\x86\x01")) == 0x0186


def test_event_payloads():
    value = bgapi.attribute_value(bgapi.Packet(0x80, 4, 5, bytes([0, 0x1C, 0, 1, 3, 7, 8, 9])))
    assert (value.connection, value.handle, value.type, value.value) == (0, 0x1C, 1, b"\x07\x08\x09")
    status = bgapi.connection_status(bgapi.Packet(
        0x80, 3, 0, bytes([0, 5]) + bytes(6) + bytes([0, 6, 0, 64, 0, 0, 0, 0xFF])))
    assert status.connected and status.interval == 6
    completed = bgapi.Packet(0x80, 4, 1, bytes([0, 0x01, 0x04, 0x19, 0]))
    assert bgapi.procedure_completed(completed) == (0, 0x0401, 0x19)


def test_bad_addresses_are_refused_with_the_expected_form():
    for text in ("FA:3A:9A:16:C4", "FA:3A:9A:16:C4:ZZ", "nonsense"):
        try:
            parse_address(text)
        except ValueError as error:
            assert "FA:3A:9A:16:C4:12" in str(error)
        else:
            raise AssertionError(f"{text!r} was accepted")
