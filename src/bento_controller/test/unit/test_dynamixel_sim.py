"""The servo-bus emulator driven by the real dynamixel_sdk over its pseudo-terminal, on both protocols.

The SDK busy-waits and would starve an emulator thread in the same process, so these tests run the
emulator in a child process (``DynamixelSimProcess``), as the driver meets it in a ROS launch.
"""

from __future__ import annotations

import contextlib
import os
import select
import signal
import subprocess
import sys
import termios
import time
from pathlib import Path

import pytest
import serial

from bento_common.waiting import wait_for

dxl = pytest.importorskip("dynamixel_sdk")

from bento_controller import control_table as ct  # noqa: E402
from bento_controller import servo_errors as se  # noqa: E402
from bento_controller.cli.dynamixel_sim import main  # noqa: E402
from bento_controller.emulator import protocol as pr  # noqa: E402
from bento_controller.emulator.dynamixel_sim import DynamixelSim  # noqa: E402
from bento_controller.emulator.faults import parse_fault  # noqa: E402
from bento_controller.emulator.sim_process import DynamixelSimProcess  # noqa: E402

CONFIG_DIR = Path(__file__).resolve().parents[2] / "config"
BENTO = str(CONFIG_DIR / "bento_arm.yaml")
MX2 = str(CONFIG_DIR / "mx2_arm.yaml")
IDS = [1, 2, 3, 4, 5]
P1_MODELS = {1: 310, 2: 320, 3: 29, 4: 29, 5: 29}
P2_MODELS = {1: 311, 2: 321, 3: 30, 4: 30, 5: 30}


SDK_LATENCY_TIMER = dxl.port_handler.LATENCY_TIMER


@pytest.fixture(autouse=True)
def tolerate_a_loaded_machine(monkeypatch):
    """The SDK waits 2 x LATENCY_TIMER + 2 ms (34 ms) for a reply. On a loaded 2-core machine the
    emulator process has been seen descheduled for 0.4 s, so replies get 2 s here, except where a
    test waits for a timeout on purpose (``sdk_timeout``)."""
    monkeypatch.setattr(dxl.port_handler, "LATENCY_TIMER", 1000)


@contextlib.contextmanager
def sdk_timeout(sim, port):
    """The SDK's own reply timeout, for calls that are meant to time out. Replies of the other
    servos that a loaded machine delays past it are then flushed, as a driver does after a timeout."""
    dxl.port_handler.LATENCY_TIMER = SDK_LATENCY_TIMER
    try:
        yield
    finally:
        dxl.port_handler.LATENCY_TIMER = 1000
        assert wait_for(lambda: sim.snapshot()["pending_replies"] == 0,
                        "sim.snapshot()['pending_replies'] == 0")
        time.sleep(0.02)
        port.ser.reset_input_buffer()


@pytest.fixture
def link(tmp_path):
    return str(tmp_path / "ttyBENTO")


def open_port(path):
    port = dxl.PortHandler(path)
    assert port.openPort()
    return port


def sdk_client(config, protocol, link):
    """(emulator process, open SDK port, packet handler), closed again when the test ends."""
    with DynamixelSimProcess(config, link=link, return_delay_us=0) as sim:
        port = open_port(link)
        yield sim, port, dxl.PacketHandler(protocol)
        port.closePort()


@pytest.fixture
def p1(link):
    yield from sdk_client(BENTO, 1.0, link)


@pytest.fixture
def p2(link):
    yield from sdk_client(MX2, 2.0, link)


def bulk_read_state(port, ph, ids):
    group = dxl.GroupBulkRead(port, ph)
    for i in ids:
        assert group.addParam(i, 34, 10)
    return group, group.txRxPacket()


def test_p1_ping_reports_model_numbers(p1):
    sim, port, ph = p1
    assert os.path.islink(sim.port) and os.readlink(sim.port) == sim.slave_path
    for servo_id, number in P1_MODELS.items():
        model, comm, error = ph.ping(port, servo_id)
        assert (model, comm, error) == (number, dxl.COMM_SUCCESS, 0)


def test_p1_read_write_and_torque(p1):
    _sim, port, ph = p1
    assert ph.read2ByteTxRx(port, 2, 6) == (1784, dxl.COMM_SUCCESS, 0)  # CW limit = joint min
    assert ph.read2ByteTxRx(port, 2, 8) == (2570, dxl.COMM_SUCCESS, 0)
    assert ph.write1ByteTxRx(port, 2, 24, 1) == (dxl.COMM_SUCCESS, 0)
    assert ph.write2ByteTxRx(port, 2, 32, 300) == (dxl.COMM_SUCCESS, 0)
    assert ph.write2ByteTxRx(port, 2, 30, 2400) == (dxl.COMM_SUCCESS, 0)
    assert ph.read1ByteTxRx(port, 2, 24) == (1, dxl.COMM_SUCCESS, 0)
    assert wait_for(lambda: ph.read2ByteTxRx(port, 2, 36)[0] == 2400,
                    "ph.read2ByteTxRx(port, 2, 36)[0] == 2400")
    # Out-of-range values and read-only registers answer with the range error bit.
    comm, error = ph.write2ByteTxRx(port, 2, 32, 1500)
    assert comm == dxl.COMM_SUCCESS and error & se.ERROR_RANGE
    comm, error = ph.write2ByteTxRx(port, 2, 36, 100)
    assert comm == dxl.COMM_SUCCESS and error & se.ERROR_RANGE
    # A goal outside the angle limits sets the angle-limit bit.
    comm, error = ph.write2ByteTxRx(port, 2, 30, 3000)
    assert comm == dxl.COMM_SUCCESS and error & se.ERROR_ANGLE_LIMIT


def test_p1_sync_write_and_bulk_read_of_five_servos(p1):
    _sim, port, ph = p1
    goals = {1: 2500, 2: 2200, 3: 1500, 4: 3000, 5: 2600}
    for i in IDS:
        assert ph.write1ByteTxRx(port, i, 24, 1) == (dxl.COMM_SUCCESS, 0)
    writer = dxl.GroupSyncWrite(port, ph, 30, 4)
    for i, goal in goals.items():
        assert writer.addParam(i, list(ct.get_table("MX-28").encode_command(goal, 0)))
    assert writer.txPacket() == dxl.COMM_SUCCESS

    def arrived():
        group, result = bulk_read_state(port, ph, IDS)
        assert result == dxl.COMM_SUCCESS
        return all(group.getData(i, 36, 2) == goals[i] for i in IDS)

    assert wait_for(arrived, "arrived")
    group, result = bulk_read_state(port, ph, IDS)
    assert result == dxl.COMM_SUCCESS
    for i in IDS:
        assert group.isAvailable(i, 34, 10)
        assert group.getData(i, 34, 2) == 1023  # Torque Limit
        assert group.getData(i, 42, 1) == 120  # 12.0 V
        assert 20 <= group.getData(i, 43, 1) <= 80
    # GroupSyncRead is Protocol 2.0 only: the SDK refuses it on 1.0.
    assert dxl.GroupSyncRead(port, ph, 34, 10).txRxPacket() == dxl.COMM_NOT_AVAILABLE


def test_p1_present_speed_sign_while_moving(p1):
    _sim, port, ph = p1
    ph.write1ByteTxRx(port, 1, 24, 1)
    ph.write2ByteTxRx(port, 1, 32, 50)
    ph.write2ByteTxRx(port, 1, 30, 1100)  # from 2048 clockwise

    def speed_and_moving():  # one read of Present Speed..Moving, so both describe the same instant
        data, comm, _ = ph.readTxRx(port, 1, 38, 9)
        assert comm == dxl.COMM_SUCCESS
        return ct.decode_p1_signed(data[0] | (data[1] << 8)), data[8]

    assert wait_for(lambda: speed_and_moving() == (-50, 1),
                    "speed_and_moving() == (-50, 1)")  # 2.4 s of travel to catch it in


def test_p1_missing_servo_times_out_and_the_others_still_answer(p1):
    sim, port, ph = p1
    assert sim.inject("missing", servo_id=3)
    with sdk_timeout(sim, port):
        assert ph.ping(port, 3)[1] == dxl.COMM_RX_TIMEOUT
    group = dxl.GroupBulkRead(port, ph)
    for i in (1, 2, 4, 5):
        group.addParam(i, 34, 10)
    assert group.txRxPacket() == dxl.COMM_SUCCESS
    group.addParam(3, 34, 10)
    with sdk_timeout(sim, port):
        assert group.txRxPacket() == dxl.COMM_RX_TIMEOUT
    sim.inject("restore", servo_id=3)
    assert ph.ping(port, 3)[1] == dxl.COMM_SUCCESS


def test_p1_corrupt_and_dropped_replies(p1):
    sim, port, ph = p1
    sim.inject("corrupt", servo_id=2, count=1)
    assert ph.read2ByteTxRx(port, 2, 36)[1] == dxl.COMM_RX_CORRUPT
    assert ph.read2ByteTxRx(port, 2, 36)[1] == dxl.COMM_SUCCESS
    sim.inject("drop", servo_id=4, count=1)
    with sdk_timeout(sim, port):
        assert ph.read2ByteTxRx(port, 4, 36)[1] == dxl.COMM_RX_TIMEOUT
    assert ph.read2ByteTxRx(port, 4, 36)[1] == dxl.COMM_SUCCESS
    snap = sim.snapshot()
    assert snap["replies_corrupted"] == 1 and snap["replies_dropped"] == 1


def test_p1_checksum_error_bit_for_a_corrupt_instruction(p1):
    _sim, port, ph = p1
    port.ser.write(bytes.fromhex("FF FF 01 02 01 FA"))  # ping with a wrong checksum
    port.setPacketTimeoutMillis(2000)  # the reply is due at once; the margin is for a loaded machine
    packet, result = ph.rxPacket(port)
    assert result == dxl.COMM_SUCCESS and packet[4] & se.ERROR_CHECKSUM


def test_p1_alarm_shutdown_is_visible_in_the_state_block(p1):
    sim, port, ph = p1
    ph.write1ByteTxRx(port, 2, 24, 1)
    sim.inject("alarm", servo_id=2, alarm="overload")
    data, comm, error = ph.readTxRx(port, 2, 34, 10)
    assert comm == dxl.COMM_SUCCESS and error & se.ERROR_OVERLOAD
    assert data[0] | (data[1] << 8) == 0  # Torque Limit 0 after the shutdown
    sim.inject("clear_alarm", servo_id=2)
    assert ph.write2ByteTxRx(port, 2, 34, 1023) == (dxl.COMM_SUCCESS, 0)
    assert ph.read2ByteTxRx(port, 2, 34) == (1023, dxl.COMM_SUCCESS, 0)


def test_p1_port_vanishes_and_reappears_at_the_same_link(p1):
    sim, port, ph = p1
    sim.inject("vanish", value=1.0)  # long enough that the link is surely gone when looked at
    assert not os.path.lexists(sim.link)
    # pyserial reports the closed pty as SerialException/OSError, or termios.error from the SDK's flush.
    with pytest.raises((serial.SerialException, OSError, termios.error)):
        for _ in range(3):
            ph.ping(port, 1)
    port.closePort()
    assert wait_for(lambda: os.path.lexists(sim.link), "os.path.lexists(sim.link)")
    port2 = open_port(sim.link)
    try:
        assert ph.ping(port2, 1)[:2] == (310, dxl.COMM_SUCCESS)
    finally:
        port2.closePort()
    assert sim.snapshot()["stats"]["reopens"] == 1


def test_p1_wire_time_includes_the_return_delay(link):
    # Factory Return Delay Time 500 us: a ping cannot come back sooner.
    with DynamixelSimProcess(BENTO, link=link) as sim:
        port = open_port(sim.port)
        ph = dxl.PacketHandler(1.0)
        start = time.perf_counter()
        for _ in range(10):
            assert ph.ping(port, 1)[1] == dxl.COMM_SUCCESS
        assert (time.perf_counter() - start) / 10 >= 500e-6 + 18 * 10 / 1e6
        assert ph.write1ByteTxRx(port, 1, 5, 0) == (dxl.COMM_SUCCESS, 0)
        assert sim.snapshot()["servos"][1]["return_delay_s"] == 0.0
        port.closePort()


def test_p2_ping_sync_read_and_sync_write(p2):
    _sim, port, ph = p2
    for servo_id, number in P2_MODELS.items():
        assert ph.ping(port, servo_id) == (number, dxl.COMM_SUCCESS, 0)
    for i in IDS:
        assert ph.write1ByteTxRx(port, i, 64, 1) == (dxl.COMM_SUCCESS, 0)
    goals = {1: 2500, 2: 2200, 3: 1500, 4: 3000, 5: 2600}
    writer = dxl.GroupSyncWrite(port, ph, 112, 8)
    for i, goal in goals.items():
        assert writer.addParam(i, list(ct.get_table("MX-28", 2.0).encode_command(goal, 200)))
    assert writer.txPacket() == dxl.COMM_SUCCESS
    start, length = ct.get_table("MX-28", 2.0).state_block
    reader = dxl.GroupSyncRead(port, ph, start, length)
    for i in IDS:
        assert reader.addParam(i)

    def arrived():
        assert reader.txRxPacket() == dxl.COMM_SUCCESS
        return all(reader.getData(i, 132, 4) == goals[i] and reader.getData(i, 122, 1) == 0 for i in IDS)

    assert wait_for(arrived, "arrived")
    for i in IDS:
        assert reader.isAvailable(i, start, length)
        assert reader.getData(i, 144, 2) == 120
        assert reader.getData(i, 128, 4) == 0


def test_p2_four_byte_value_that_needs_byte_stuffing(p2):
    _sim, port, ph = p2
    # Homing Offset 0x00FDFFFF puts FF FF FD in the parameters of both the write and the read reply.
    assert ph.write4ByteTxRx(port, 3, 20, 0x00FDFFFF) == (dxl.COMM_SUCCESS, 0)
    assert ph.read4ByteTxRx(port, 3, 20) == (0x00FDFFFF, dxl.COMM_SUCCESS, 0)


def test_p2_errors_missing_servo_and_broadcast_ping(p2):
    sim, port, ph = p2
    comm, error = ph.write4ByteTxRx(port, 2, 116, 4000)  # outside the position limits
    assert comm == dxl.COMM_SUCCESS and error == se.P2_ERROR_DATA_LIMIT
    ph.write1ByteTxRx(port, 2, 64, 1)
    comm, error = ph.write1ByteTxRx(port, 2, 9, 0)  # EEPROM with torque on
    assert comm == dxl.COMM_SUCCESS and error == se.P2_ERROR_ACCESS
    sim.inject("missing", servo_id=5)
    found, comm = ph.broadcastPing(port)
    assert comm == dxl.COMM_SUCCESS and sorted(found) == [1, 2, 3, 4]
    reader = dxl.GroupSyncRead(port, ph, 132, 4)
    for i in IDS:
        reader.addParam(i)
    with sdk_timeout(sim, port):
        assert reader.txRxPacket() == dxl.COMM_RX_TIMEOUT


def test_p2_alarm_sets_the_alert_bit_and_needs_a_reboot(p2):
    sim, port, ph = p2
    ph.write1ByteTxRx(port, 1, 64, 1)
    sim.inject("alarm", servo_id=1, alarm="overheat")
    value, comm, error = ph.read1ByteTxRx(port, 1, 70)
    assert comm == dxl.COMM_SUCCESS and error & se.P2_ERROR_ALERT and value == se.HW_ERROR_OVERHEATING
    assert ph.read1ByteTxRx(port, 1, 64)[0] == 0
    sim.inject("clear_alarm", servo_id=1)
    assert ph.reboot(port, 1) == (dxl.COMM_SUCCESS, se.P2_ERROR_ALERT)
    assert ph.read1ByteTxRx(port, 1, 70) == (0, dxl.COMM_SUCCESS, 0)


def test_p2_corrupt_reply_is_detected(p2):
    sim, port, ph = p2
    sim.inject("corrupt", count=1)
    assert ph.read4ByteTxRx(port, 1, 132)[1] == dxl.COMM_RX_CORRUPT
    assert ph.read4ByteTxRx(port, 1, 132)[1] == dxl.COMM_SUCCESS


def test_fault_specs_and_errors(p1):
    sim, port, ph = p1
    assert parse_fault("alarm:2:overload") == {"fault": "alarm", "servo_id": 2, "alarm": "overload"}
    assert parse_fault("drop:0:-1") == {"fault": "drop", "servo_id": 0, "count": -1}
    assert parse_fault("vanish:1.5") == {"fault": "vanish", "value": 1.5}
    with pytest.raises(ValueError):
        parse_fault("explode:1")
    with pytest.raises(ValueError):
        sim.inject("alarm", servo_id=1, alarm="bored")
    with pytest.raises(ValueError):
        sim.inject("missing")
    with pytest.raises(KeyError):
        sim.inject("missing", servo_id=9)
    sim.inject("latency", value=0.002)
    sim.inject("missing", servo_id=1)
    assert sim.inject("clear") == "all faults cleared"
    snap = sim.snapshot()
    assert snap["latency_s"] == 0.0 and not snap["missing"]
    assert ph.ping(port, 1)[1] == dxl.COMM_SUCCESS


def test_cli_rejects_a_bad_configuration(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("bus: {}\njoints: []\n")
    assert main(["--config", str(bad)]) == 2
    assert "invalid arm configuration" in capsys.readouterr().err


def test_link_refuses_to_replace_a_regular_file(tmp_path):
    path = tmp_path / "not_a_link"
    path.write_text("keep")
    sim = DynamixelSimProcess(BENTO, link=str(path))
    with pytest.raises(FileExistsError):
        sim.start()
    sim.stop()
    assert path.read_text() == "keep"
    with pytest.raises(FileExistsError):
        DynamixelSim.from_arm_config(BENTO, link=str(path)).start()


def exchange(fd: int, packet: bytes, timeout: float = 5.0) -> bytes:
    """Send one packet and collect the reply bytes, waiting in select (never busy)."""
    os.write(fd, packet)
    data = b""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        ready, _, _ = select.select([fd], [], [], 0.05)
        if ready:
            data += os.read(fd, 4096)
            if len(data) >= 6 and len(data) >= data[3] + 4:
                return data
    return data


def test_in_process_emulator_vanishes_until_cleared(link):
    # In-process use (the ROS node, the driver's tests) with a client that waits in select.
    with DynamixelSim.from_arm_config(BENTO, link=link, return_delay_us=0) as sim:
        ping = pr.encode_instruction(1.0, 1, pr.PING)
        fd = os.open(link, os.O_RDWR | os.O_NOCTTY)
        try:
            assert exchange(fd, ping) == pr.encode_status(1.0, 1, 0)
            sim.inject("vanish")
            assert not os.path.lexists(link) and sim.vanished
            with pytest.raises(OSError):
                exchange(fd, ping, timeout=0.5)
        finally:
            os.close(fd)
        sim.inject("clear")
        assert os.path.islink(link) and not sim.vanished
        fd = os.open(link, os.O_RDWR | os.O_NOCTTY)
        try:
            assert exchange(fd, ping) == pr.encode_status(1.0, 1, 0)
        finally:
            os.close(fd)
        snap = sim.snapshot()
        assert snap["stats"]["reopens"] == 1 and snap["stats"]["replies"] == 2
        assert sim.timing_report().startswith("2 packets, 2 replies")


@pytest.mark.parametrize("stop_signal", [signal.SIGINT, signal.SIGTERM])
def test_cli_serves_until_interrupted(link, stop_signal):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "bento_controller.cli.dynamixel_sim",
            "--config",
            MX2,
            "--link",
            link,
            "--return-delay-us",
            "0",
            "--fault",
            "missing:5",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        lines = []
        for line in proc.stdout:
            lines.append(line)
            if line.startswith("PORT "):
                break
        assert lines and lines[-1].split() == ["PORT", link], lines
        port = open_port(link)
        ph = dxl.PacketHandler(2.0)
        assert ph.ping(port, 1) == (311, dxl.COMM_SUCCESS, 0)
        port.closePort()
        proc.send_signal(stop_signal)
        out, _ = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0
    assert "servo 5 no longer answers" in "".join(lines)
    assert "packets" in out and not os.path.lexists(link)
