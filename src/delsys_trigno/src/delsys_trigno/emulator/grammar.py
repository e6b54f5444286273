"""The command grammar of the Trigno Control Utility's SDK server: the reply to each command.

A part of :class:`~delsys_trigno.emulator.trigno_sim.TrignoSim`, kept apart from its network and its
streaming: the replies read and set the emulator's state (sensors, settings, streaming) under its lock.
"""

from __future__ import annotations

import re

from delsys_trigno.emulator.sensors import SimSensor, aux_slots
from delsys_trigno.protocol import (
    AUX_SAMPLES_PER_FRAME,
    MODE_NAMES,
    REPLY_CANNOT_COMPLETE,
    REPLY_INVALID,
    REPLY_OK,
    SENSOR_COUNT,
    im_aux_layout,
)

PROTOCOL_VERSION = "3.6.0"


class CommandGrammar:
    """The replies of TrignoSim: ``respond`` answers one command from the emulator's state."""

    def respond(self, command: str) -> str:
        """The reply text (without terminator) the TCU gives to one command."""
        cmd = " ".join(command.upper().split())
        with self._lock:
            m = re.fullmatch(r"SENSOR (\d+) (.+)", cmd)
            if m:
                return self._sensor_reply(int(m.group(1)), m.group(2))
            return self._base_reply(cmd)

    def _base_reply(self, cmd: str) -> str:
        settings = {
            "BACKWARDS COMPATIBILITY": "backwards_compatibility",
            "UPSAMPLE": "upsample",
        }
        if cmd == "START":
            return REPLY_OK
        if cmd == "STOP":
            self.streaming = False
            return REPLY_OK
        if cmd == "QUIT":
            self.streaming = False
            return REPLY_OK
        m = re.fullmatch(r"(BACKWARDS COMPATIBILITY|UPSAMPLE) (ON|OFF)", cmd)
        if m:
            if self.streaming:
                return REPLY_CANNOT_COMPLETE
            setattr(self, settings[m.group(1)], m.group(2) == "ON")
            return REPLY_OK
        if cmd == "BACKWARDS COMPATIBILITY?":
            return "YES" if self.backwards_compatibility else "NO"
        if cmd in ("UPSAMPLING?", "UPSAMPLE?"):
            return "UPSAMPLING ON" if self.upsample else "UPSAMPLING OFF"
        m = re.fullmatch(r"ENDIAN (LITTLE|BIG)", cmd)
        if m:
            if self.streaming:
                return REPLY_CANNOT_COMPLETE
            self.little_endian = m.group(1) == "LITTLE"
            return REPLY_OK
        if cmd == "ENDIANNESS?":
            return "LITTLE" if self.little_endian else "BIG"
        m = re.fullmatch(r"TRIGGER (START|STOP) (ON|OFF)", cmd)
        if m:
            setattr(
                self, "trigger_start" if m.group(1) == "START" else "trigger_stop_armed", m.group(2) == "ON"
            )
            return REPLY_OK
        if cmd == "TRIGGER?":
            return "TRIGGER START {} STOP {}".format(
                "ON" if self.trigger_start else "OFF",
                "ON" if self.trigger_stop_armed else "OFF",
            )
        if cmd == "FRAME INTERVAL?":
            return f"{self.frame_interval:g}"
        if cmd == "MAX SAMPLES EMG?":
            return str(self.emg_samples_per_frame)
        if cmd == "MAX SAMPLES AUX?":
            return str(AUX_SAMPLES_PER_FRAME)
        if cmd == "BASE FIRMWARE?":
            return f"Firmware: {PROTOCOL_VERSION}"
        if cmd == "BASE SERIAL?":
            return "BID: 000000"
        if cmd == "VERSION?":
            return PROTOCOL_VERSION
        if cmd == "MASTER?":
            return "YES"
        if cmd == "MASTER":
            return "NEW MASTER"
        return REPLY_INVALID

    def _sensor_reply(self, n: int, query: str) -> str:
        if not 1 <= n <= SENSOR_COUNT:
            return REPLY_INVALID
        sensor = self.sensors[n - 1]
        if query == "PAIRED?":
            return "YES" if sensor.paired else "NO"
        if query == "PAIR":
            sensor.paired = True
            return "COMPLETE"
        known = re.fullmatch(
            r"ACTIVE\?|TYPE\?|MODE\?|SETMODE \d+|SERIAL\?|FIRMWARE\?|(EMG|AUX)?CHANNELCOUNT\?|STARTINDEX\?"
            r"|RANGE\?|BANDWIDTH\?|CHANNEL \d+ (RATE|SAMPLES|UNITS|GAIN)\?",
            query,
        )
        if not known:
            return REPLY_INVALID
        if not sensor.paired:
            return REPLY_CANNOT_COMPLETE
        layout = self._channel_layout(sensor)
        if query == "ACTIVE?":
            return "YES"
        if query == "TYPE?":
            return sensor.type
        if query == "MODE?":
            return str(sensor.mode)
        if query.startswith("SETMODE"):
            mode = int(query.split()[1])
            if mode not in MODE_NAMES:
                return REPLY_INVALID
            if self.streaming:
                return REPLY_CANNOT_COMPLETE
            sensor.mode = mode
            return f"SENSOR {n} SET TO MODE {mode}"
        if query == "SERIAL?":
            return f"SP-W02C-{1000 + n:04d}"
        if query == "FIRMWARE?":
            return PROTOCOL_VERSION
        if query == "EMGCHANNELCOUNT?":
            return "1"
        if query == "AUXCHANNELCOUNT?":
            return str(len(layout) - 1)
        if query == "CHANNELCOUNT?":
            return str(len(layout))
        if query == "STARTINDEX?":
            return str(n)
        if query == "RANGE?":
            return "HIGH"
        if query == "BANDWIDTH?":
            return "WIDE"
        m = re.fullmatch(r"CHANNEL (\d+) (RATE|SAMPLES|UNITS|GAIN)\?", query)
        assert m is not None
        channel = int(m.group(1))
        if not 1 <= channel <= len(layout):
            return REPLY_INVALID
        rate, samples, unit, gain = layout[channel - 1]
        return {"RATE": f"{rate:.15g}", "SAMPLES": str(samples), "UNITS": unit, "GAIN": f"{gain:g}"}[
            m.group(2)
        ]

    def _channel_layout(self, sensor: SimSensor):
        channels = [(self.emg_rate, self.emg_samples_per_frame, "V", 300.0)]
        names = im_aux_layout(sensor.mode)
        if not names:
            units = {"acc": "g", "gyro": "deg/s", "mag": "uT", "quat": "1"}
            slots = aux_slots(sensor.mode, sensor.type)
            names = tuple(("", units[q]) for q in slots for _ in range(4 if q == "quat" else 3))
        for _, unit in names:
            channels.append((self.aux_rate, AUX_SAMPLES_PER_FRAME, unit, 1.0))
        return channels
