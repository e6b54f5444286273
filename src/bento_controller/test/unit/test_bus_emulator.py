"""The servo bus as packets in, replies out (no pty): ordering, broadcasts, addressing and faults."""

from __future__ import annotations

import pytest

from bento_controller import control_table as ct
from bento_controller import servo_errors as se
from bento_controller.emulator import protocol as pr
from bento_controller.emulator.bus_emulator import EmulatedServoBus
from bento_controller.emulator.servo_model import SimulatedServo


def make_bus(protocol: float, ids=(1, 2, 3), delay_us: int = 0) -> EmulatedServoBus:
    servos = [
        SimulatedServo("MX-28", servo_id=i, protocol=protocol, return_delay_us=delay_us, baud=1000000)
        for i in ids
    ]
    return EmulatedServoBus(servos, protocol, 1000000)


def ask(bus: EmulatedServoBus, packet_id: int, instruction: int, params: bytes = b""):
    raw = pr.encode_instruction(bus.protocol, packet_id, instruction, params)
    replies = bus.handle(pr.decode_packet(bus.protocol, raw))
    return [pr.decode_packet(bus.protocol, r.data, status=True) for r in replies], replies


def test_p1_bulk_read_answers_in_listed_order_once_per_id():
    bus = make_bus(1.0)
    params = bytes([0, 2, 3, 36, 10, 1, 34, 2, 9, 36, 2, 3, 0])  # ID 9 absent, ID 3 listed twice
    statuses, replies = ask(bus, ct.BROADCAST_ID, pr.BULK_READ, params)
    assert [s.id for s in statuses] == [3, 1]
    assert statuses[0].params == (2048).to_bytes(2, "little")
    assert len(statuses[1].params) == 10
    assert all(r.delay_s == 0.0 for r in replies)


def test_broadcast_writes_get_no_reply_and_apply_to_every_listed_servo():
    bus = make_bus(1.0)
    params = bytes([30, 4, 1, 0x00, 0x09, 10, 0, 3, 0x00, 0x06, 20, 0])
    assert ask(bus, ct.BROADCAST_ID, pr.SYNC_WRITE, params)[0] == []
    assert bus.servo(1).goal_position == 0x900 and bus.servo(1).goal_speed == 10
    assert bus.servo(3).goal_position == 0x600 and bus.servo(2).goal_position == 2048
    assert ask(bus, ct.BROADCAST_ID, pr.WRITE, bytes([25, 1]))[0] == []
    assert all(s.get("led") == 1 for s in bus.servos)


def test_reg_write_waits_for_action():
    bus = make_bus(1.0)
    statuses, _ = ask(bus, 2, pr.REG_WRITE, bytes([30, 0x00, 0x0A]))
    assert statuses[0].error == 0 and bus.servo(2).goal_position == 2048
    assert ask(bus, ct.BROADCAST_ID, pr.ACTION)[0] == []
    assert bus.servo(2).goal_position == 0xA00
    statuses, _ = ask(bus, 2, pr.ACTION)
    assert statuses[0].error & se.ERROR_INSTRUCTION  # nothing registered


def test_unknown_instruction_and_status_return_level():
    bus = make_bus(1.0)
    assert ask(bus, 1, pr.FACTORY_RESET)[0][0].error & se.ERROR_INSTRUCTION
    ask(bus, 1, pr.WRITE, bytes([16, 1]))  # Status Return Level 1: answer PING and READ only
    assert ask(bus, 1, pr.WRITE, bytes([25, 1]))[0] == []
    assert len(ask(bus, 1, pr.READ, bytes([25, 1]))[0]) == 1
    ask(bus, 1, pr.WRITE, bytes([16, 0]))  # level 0: PING only
    assert ask(bus, 1, pr.READ, bytes([25, 1]))[0] == []
    assert len(ask(bus, 1, pr.PING)[0]) == 1


def test_changing_id_and_baud_rate_readdress_the_servo():
    bus = make_bus(1.0)
    ask(bus, 2, pr.WRITE, bytes([3, 7]))
    assert ask(bus, 2, pr.PING)[0] == [] and ask(bus, 7, pr.PING)[0][0].id == 7
    ask(bus, 7, pr.WRITE, bytes([4, 34]))  # 57600 bps: no longer on this 1 Mbps bus
    assert ask(bus, 7, pr.PING)[0] == []


def test_p2_sync_and_bulk_read_and_bulk_write():
    bus = make_bus(2.0)
    statuses, _ = ask(bus, ct.BROADCAST_ID, pr.SYNC_READ, bytes([132, 0, 4, 0, 3, 1]))
    assert [(s.id, int.from_bytes(s.params, "little")) for s in statuses] == [(3, 2048), (1, 2048)]
    params = bytes([2, 116, 0, 4, 0]) + (1000).to_bytes(4, "little") + bytes([1, 65, 0, 1, 0, 1])
    assert ask(bus, ct.BROADCAST_ID, pr.BULK_WRITE, params)[0] == []
    assert bus.servo(2).goal_position == 1000 and bus.servo(1).get("led") == 1
    statuses, _ = ask(bus, ct.BROADCAST_ID, pr.BULK_READ, bytes([2, 116, 0, 4, 0, 1, 65, 0, 1, 0]))
    assert [(s.id, s.params) for s in statuses] == [(2, (1000).to_bytes(4, "little")), (1, b"\x01")]
    statuses, _ = ask(bus, ct.BROADCAST_ID, pr.PING)
    assert [s.id for s in statuses] == [1, 2, 3] and statuses[0].params == bytes([30, 0, 46])
    assert ask(bus, 1, pr.READ, bytes([0, 0]))[0][0].error == se.P2_ERROR_DATA_LENGTH
    assert ask(bus, 1, 0x7E)[0][0].error == se.P2_ERROR_INSTRUCTION


def test_faults_drop_corrupt_latency_missing():
    bus = make_bus(1.0, delay_us=100)
    bus.set_latency(0.002)
    _, replies = ask(bus, 1, pr.PING)
    assert replies[0].delay_s == pytest.approx(0.0021)
    bus.drop_replies(None, 2)
    assert ask(bus, 1, pr.PING)[1] == [] and ask(bus, 2, pr.PING)[1] == []
    assert len(ask(bus, 3, pr.PING)[1]) == 1
    bus.corrupt_replies(2, -1)
    for _ in range(3):
        raw = bus.handle(pr.decode_packet(1.0, pr.encode_instruction(1.0, 2, pr.PING)))[0].data
        assert not pr.PacketParser(1.0, status=True).feed(raw)[0].valid
    bus.remove_servo(1)
    assert ask(bus, 1, pr.PING)[1] == []
    ask(bus, 1, pr.WRITE, bytes([25, 1]))
    assert bus.servo(1).get("led") == 0  # a missing servo hears nothing either
    bus.clear_faults()
    assert len(ask(bus, 1, pr.PING)[1]) == 1 and len(ask(bus, 2, pr.PING)[0]) == 1
    with pytest.raises(ValueError):
        bus.set_latency(-1.0)
    with pytest.raises(KeyError):
        bus.remove_servo(42)


@pytest.mark.parametrize("protocol", [1.0, 2.0])
def test_refused_read_answers_with_the_error_and_zeros(protocol):
    bus = make_bus(protocol)
    params = bytes([70, 10]) if protocol == 1.0 else bytes([250, 0, 10, 0])
    status = ask(bus, 1, pr.READ, params)[0][0]
    assert status.error == (se.ERROR_RANGE if protocol == 1.0 else se.P2_ERROR_DATA_RANGE)
    assert status.params == bytes(10)


def test_bus_refuses_mixed_protocols_and_duplicate_ids():
    with pytest.raises(ValueError):
        EmulatedServoBus([SimulatedServo("MX-28", protocol=2.0)], 1.0)
    with pytest.raises(ValueError):
        EmulatedServoBus([SimulatedServo("MX-28", servo_id=1), SimulatedServo("MX-64", servo_id=1)], 1.0)
