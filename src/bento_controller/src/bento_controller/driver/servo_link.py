"""The packets of one Dynamixel bus: its port, single-servo transactions, the state read, the sync write.

The state read is sent with the packet handler's ``bulkReadTx`` (Protocol 1.0) or ``syncReadTx``
(2.0) and the replies are collected packet by packet, rather than through
``GroupBulkRead``/``GroupSyncRead``: the SDK's P1 GroupBulkRead raises TypeError from 3.8.2 on, the
group classes drop the status error byte the alarms need, and they abandon the remaining servos at
the first missing reply.

The SDK polls its non-blocking port in a loop while it waits for a reply. Here every wait blocks in
``select`` instead, which keeps the driver's CPU use low and leaves the GIL to other threads of the
process. Single-servo transactions are retried, flushing a late reply first, so a reply that missed
its timeout is never taken for the answer to the next request. This module holds no policy (what
to command, when to retry the port): :class:`bento_controller.driver.bus.ServoBusDriver` does.
"""

from __future__ import annotations

import contextlib
import inspect
import select
import termios
import time
from dataclasses import dataclass
from typing import Callable, Sequence

import dynamixel_sdk as sdk
from dynamixel_sdk import protocol1_packet_handler as sdk_p1
from dynamixel_sdk import protocol2_packet_handler as sdk_p2
from serial import SerialException

from bento_common.errors import StartupError
from bento_common.ports.serial_lock import PortLock
from bento_controller import control_table as ct
from bento_controller.config import ArmConfig
from bento_controller.servo_errors import P1_ALARM_BITS, P2_ERROR_CODE_MASK

# Status packet layout as the SDK returns it: (ID index, error byte index, first data byte, overhead).
_STATUS_LAYOUT = {
    ct.PROTOCOL_1: (sdk_p1.PKT_ID, sdk_p1.PKT_ERROR, sdk_p1.PKT_PARAMETER0, sdk_p1.PKT_PARAMETER0 + 1),
    ct.PROTOCOL_2: (sdk_p2.PKT_ID, sdk_p2.PKT_ERROR, sdk_p2.PKT_PARAMETER0 + 1, sdk_p2.PKT_PARAMETER0 + 3),
}
# The SDK's own reply timeout: two USB latency periods plus 2 ms, on top of the wire time.
_SDK_TIMEOUT_MARGIN_S = (2.0 * sdk.port_handler.LATENCY_TIMER + 2.0) / 1000.0
_ATTEMPTS = 3
# Single-servo transactions (start-up, services) wait at least this long for a reply [ms], so a busy
# host does not turn a late reply into a failed torque-on.
_TRANSACTION_TIMEOUT_MS = 100.0
# What a vanished port raises: pyserial errors, OS errors (EIO) and termios errors from tcflush.
PORT_ERRORS = (OSError, SerialException, termios.error)


@dataclass(frozen=True)
class StateReply:
    """One servo's answer to the state read: its state block, or why there is none."""

    block: bytes | None = None  # None: no usable reply
    error: int = 0  # the status packet's error byte
    corrupt: bool = False  # a reply came but failed its checksum or was short (else: timed out)


class ServoLink:
    """The port and packet handler of one bus; every method must be called under the bus's lock."""

    def __init__(self, arm: ArmConfig, port_factory: Callable[[str], sdk.PortHandler] = sdk.PortHandler,
                 clock: Callable[[], float] = time.monotonic):
        self.arm = arm
        self.protocol = arm.bus.protocol
        self.tables = [ct.get_table(j.model, self.protocol) for j in arm.joints]
        self.ph = sdk.PacketHandler(self.protocol)
        self.port: sdk.PortHandler | None = None
        self._lock = PortLock(arm.bus.port)
        self.read_stamp = 0.0  # wall-clock time the last state read went out [s since the epoch]
        self._port_factory = port_factory
        self._clock = clock
        self._state_addr, self._state_len = self.tables[0].state_block
        self._command_addr, self._command_len = self.tables[0].command_block
        self._byte_time = 10.0 / arm.bus.baud
        # dynamixel-sdk 4.x added a fast_option argument to the P2 syncReadTx; plain SYNC READ is False.
        sync_read = getattr(self.ph, "syncReadTx", None)
        takes_fast = sync_read is not None and "fast_option" in inspect.signature(sync_read).parameters
        self._sync_read_extra: tuple = (False,) if takes_fast else ()

    # -- the port ------------------------------------------------------------------------------
    @property
    def is_open(self) -> bool:
        return self.port is not None

    def open(self) -> None:
        """Open the configured port; PORT_ERRORS when it is not there, StartupError for a bad baud or
        when another process holds the port (PortInUseError names it)."""
        self._lock.acquire()  # before the SDK opens (and flushes) the port another driver may be using
        port = self._port_factory(self.arm.bus.port)
        try:
            if not port.setBaudRate(self.arm.bus.baud):
                raise StartupError(f"baud {self.arm.bus.baud} is not supported by the serial driver")
        except BaseException:
            self._lock.release()
            raise
        sdk_timeout, sdk_read = port.setPacketTimeout, port.readPort

        def patient_timeout(packet_length: int) -> None:
            # The per-cycle state read sets its own, shorter timeout after this.
            sdk_timeout(packet_length)
            port.packet_timeout = max(port.packet_timeout, _TRANSACTION_TIMEOUT_MS)

        def read_without_spinning(length: int):
            data = sdk_read(length)
            if not data:  # nothing yet: sleep until a byte comes or the packet times out
                remaining_ms = port.packet_timeout - port.getTimeSinceStart()
                if remaining_ms > 0:
                    select.select([port.ser.fileno()], [], [], remaining_ms / 1000.0)
                    data = sdk_read(length)
            return data

        port.setPacketTimeout = patient_timeout
        port.readPort = read_without_spinning
        self.port = port

    def close(self) -> None:
        if self.port is not None:
            with contextlib.suppress(*PORT_ERRORS, AttributeError):
                self.port.closePort()
        self.port = None
        self._lock.release()

    def result_text(self, result: int) -> str:
        return self.ph.getTxRxResult(result)

    # -- single-servo transactions -------------------------------------------------------------
    def _transact(self, call: Callable[[], tuple], size: int | None = None) -> tuple:
        """Run a single-servo SDK transaction with retries; ``size`` = expected data length of a read."""
        outcome: tuple = ([], sdk.COMM_RX_TIMEOUT, 0)
        for _ in range(_ATTEMPTS):
            self.port.ser.reset_input_buffer()
            outcome = call()
            result = outcome[-2]
            if result == sdk.COMM_SUCCESS and (size is None or len(outcome[0]) == size):
                return outcome
            if result == sdk.COMM_SUCCESS:
                outcome = (outcome[0], sdk.COMM_RX_CORRUPT, outcome[-1])
        return outcome

    def read(self, index: int, name: str) -> tuple[int | None, int]:
        """(value or None, SDK result) of one register of joint ``index``."""
        reg, servo_id = self.tables[index][name], self.arm.joints[index].id
        value, result, _ = self._transact(
            lambda: self.ph.readTxRx(self.port, servo_id, reg.address, reg.size), reg.size)
        if result != sdk.COMM_SUCCESS:
            return None, result
        return int.from_bytes(bytes(value), "little"), result

    def read_register(self, index: int, name: str) -> int | None:
        return self.read(index, name)[0]

    def write_register(self, index: int, name: str, value: int) -> tuple[bool, str]:
        joint, reg = self.arm.joints[index], self.tables[index][name]
        data = list(int(value).to_bytes(reg.size, "little"))
        result, error = self._transact(
            lambda: self.ph.writeTxRx(self.port, joint.id, reg.address, reg.size, data))
        if result != sdk.COMM_SUCCESS:
            return False, f"joint '{joint.name}': writing {name} failed ({self.result_text(result)})"
        # Alarm bits ride along on every status packet; only instruction errors mean "refused".
        refused = error & P2_ERROR_CODE_MASK if self.protocol == ct.PROTOCOL_2 else error & ~P1_ALARM_BITS
        if refused:
            return False, f"joint '{joint.name}': writing {name} refused ({self.ph.getRxPacketError(error)})"
        return True, ""

    def reboot(self, index: int) -> str:
        """Protocol 2.0 REBOOT of joint ``index``'s servo; the SDK's description of the outcome."""
        servo_id = self.arm.joints[index].id
        result, _ = self._transact(lambda: self.ph.reboot(self.port, servo_id))
        return self.result_text(result)

    # -- the cycle -----------------------------------------------------------------------------
    def read_state(self) -> list[StateReply]:
        """One BULK READ (P1) or SYNC READ (P2) of every servo's state block, replies by joint."""
        port, ph = self.port, self.ph
        ids = [j.id for j in self.arm.joints]
        port.ser.reset_input_buffer()
        if self.protocol == ct.PROTOCOL_1:
            param: list[int] = []
            for servo_id in ids:
                param += [self._state_len, servo_id, self._state_addr]
            result = ph.bulkReadTx(port, param, len(param))
        else:
            result = ph.syncReadTx(port, self._state_addr, self._state_len, ids, len(ids),
                                   *self._sync_read_extra)
        self.read_stamp = time.time()
        if result != sdk.COMM_SUCCESS:
            port.is_using = False
            raise SerialException(f"sending the state read failed ({ph.getTxRxResult(result)})")
        id_at, error_at, data_at, overhead = _STATUS_LAYOUT[self.protocol]
        reply_len = overhead + self._state_len
        deadline = self._clock() + self._reply_timeout(reply_len * len(ids))
        replies = [StateReply()] * len(ids)
        pending = {servo_id: k for k, servo_id in enumerate(ids)}
        order = list(ids)  # replies come in request order
        received = 0
        while pending:
            remaining = deadline - self._clock()
            self._await_bytes(reply_len * (len(ids) - received), remaining)
            port.setPacketTimeoutMillis(max(remaining, 0.0) * 1000.0)
            packet, result = ph.rxPacket(port)
            received += 1
            if result == sdk.COMM_SUCCESS and packet[id_at] in pending:
                servo_id = packet[id_at]
                order.remove(servo_id)
                data = bytes(packet[data_at:data_at + self._state_len])
                replies[pending.pop(servo_id)] = StateReply(data, packet[error_at]) \
                    if len(data) == self._state_len else StateReply(corrupt=True)
            elif result == sdk.COMM_SUCCESS:
                continue  # a stray reply (an ID we did not ask): skip it
            elif result == sdk.COMM_RX_CORRUPT:
                replies[pending.pop(order.pop(0))] = StateReply(corrupt=True)  # the next one was garbled
            else:
                pending.clear()  # a timeout: every servo not heard from keeps StateReply()
        port.is_using = False
        return replies

    def _reply_timeout(self, reply_bytes: int) -> float:
        if self.arm.bus.comm_timeout is not None:
            return self.arm.bus.comm_timeout
        return reply_bytes * self._byte_time + _SDK_TIMEOUT_MARGIN_S

    def _await_bytes(self, count: int, timeout: float) -> None:
        """Block until ``count`` bytes are buffered or ``timeout`` passes: one wake-up per burst."""
        ser = self.port.ser
        deadline = self._clock() + timeout
        while True:
            waiting = ser.in_waiting
            remaining = deadline - self._clock()
            if waiting >= count or remaining <= 0:
                return
            if waiting == 0:
                select.select([ser.fileno()], [], [], remaining)
            else:
                time.sleep(min(remaining, (count - waiting) * self._byte_time))

    def sync_write(self, goals: Sequence[tuple[int, int, int]]) -> None:
        """One SYNC WRITE of (joint index, goal position, goal speed) for the listed joints."""
        param: list[int] = []
        for index, goal, speed in goals:
            param.append(self.arm.joints[index].id)
            param += list(self.tables[index].encode_command(goal, speed))
        result = self.ph.syncWriteTxOnly(self.port, self._command_addr, self._command_len, param, len(param))
        self.port.is_using = False
        if result != sdk.COMM_SUCCESS:
            raise SerialException(f"sync write failed ({self.result_text(result)})")


def wire_limit(arm: ArmConfig, return_delay_us: float) -> float:
    """Full cycles per second the wire allows: the state read, every reply and the sync write.

    Counts 10 bits per byte at the configured baud plus one Return Delay Time per reply; USB and
    host latency come on top on real hardware.
    """
    table = ct.get_table(arm.joints[0].model, arm.bus.protocol)
    n = len(arm.joints)
    _, state_len = table.state_block
    _, command_len = table.command_block
    if arm.bus.protocol == ct.PROTOCOL_1:
        request = 7 + 3 * n
        replies = n * (6 + state_len)
        write = 8 + n * (1 + command_len)
    else:
        request = 14 + n
        replies = n * (11 + state_len)
        write = 14 + n * (1 + command_len)
    seconds = (request + replies + write) * 10.0 / arm.bus.baud + n * return_delay_us * 1e-6
    return 1.0 / seconds
