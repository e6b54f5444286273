"""Streaming of the emulated base station: frames acquired on its own sample clock and sent to clients.

A part of :class:`~delsys_trigno.emulator.trigno_sim.TrignoSim`, kept apart from its network and its
command grammar. Frame f of a session is due at session_start + (f + 1) x frame_interval; the faults
that act on data (stalls, dropped or misaligned bytes, a short write) are applied as each frame is sent.
"""

from __future__ import annotations

import math
import time

import numpy as np

from delsys_trigno.emulator.codec import encode_samples
from delsys_trigno.emulator.sensors import aux_slots
from delsys_trigno.protocol import AUX_SAMPLES_PER_FRAME, ORIENTATION_MODES, SENSOR_COUNT


class FrameStreaming:
    """The streaming loop of TrignoSim (its ``_pace`` thread), and the frames it builds and sends."""

    def _begin_streaming(self) -> None:
        self.streaming = True
        self.sessions += 1
        begin = time.time() + self.start_delay
        if self.clock_start is None:
            self.clock_start = begin
        self.session_frame = max(0, math.ceil((begin - self.clock_start) / self.frame_interval))
        self.session_start = self.clock_start + self.session_frame * self.frame_interval
        self._backlog = {}
        self._wake.notify_all()
        if self.on_start is not None:
            self.on_start(self.session_start)

    def _pace(self) -> None:
        frame = 0
        session = -1
        emg_index = aux_index = 0
        while True:
            with self._lock:
                while self._running and not self.streaming:
                    self._wake.wait(0.1)
                if not self._running:
                    return
                if session != self.sessions:
                    session = self.sessions
                    frame = 0
                    emg_index = self.session_frame * self.emg_samples_per_frame
                    aux_index = self.session_frame * AUX_SAMPLES_PER_FRAME
                    self.signal.seek(emg_index, aux_index)
                due = self.session_start + (frame + 1) * self.frame_interval
            delay = due - time.time()
            if delay > 0:
                time.sleep(min(delay, 0.05))
                continue
            with self._lock:
                if not self.streaming or session != self.sessions:
                    continue
                if self._close_at is not None and self.session_frame + frame >= self._close_at:
                    self._close_at = None
                    self.close_connections()
                    continue
                payloads = self._frame(emg_index, aux_index)
                emg_index += self.emg_samples_per_frame
                aux_index += AUX_SAMPLES_PER_FRAME
                frame += 1
                self.frames += 1
                self._dispatch(payloads)

    def _frame(self, emg_index: int, aux_index: int) -> dict[str, bytes]:
        paired = np.array([s.paired for s in self.sensors], dtype=float)
        emg = self.signal.emg(self.emg_samples_per_frame) * paired[None, :]
        if self._absurd is not None:
            until, sensors, volts = self._absurd
            if time.time() < until:
                signs = np.where(np.arange(len(emg)) % 2 == 0, 1.0, -1.0)
                emg[:, [s - 1 for s in sensors]] = volts * signs[:, None]
            else:
                self._absurd = None
        t = (aux_index + np.arange(AUX_SAMPLES_PER_FRAME)) / self.aux_rate
        block = self.signal.aux(t)
        n = AUX_SAMPLES_PER_FRAME
        acc = np.zeros((n, SENSOR_COUNT, 3))
        im_aux = np.zeros((n, SENSOR_COUNT, 9))
        for i, sensor in enumerate(self.sensors):
            if not sensor.paired:
                continue
            slots = aux_slots(sensor.mode, sensor.type)
            if "acc" in slots or sensor.mode in ORIENTATION_MODES:
                acc[:, i, :] = block["acc"][:, i, :]
            pos = 0
            for quantity in slots:
                width = block[quantity].shape[-1]
                im_aux[:, i, pos : pos + width] = block[quantity][:, i, :]
                pos += width
        emg_bytes = encode_samples(emg, self.little_endian)
        return {
            "emg": emg_bytes,
            "im_emg": emg_bytes,
            "acc": encode_samples(acc.reshape(n, -1), self.little_endian),
            "im_aux": encode_samples(im_aux.reshape(n, -1), self.little_endian),
        }

    def _dispatch(self, payloads: dict[str, bytes]) -> None:
        now = time.time()
        stalled = now < self._stall_until
        for stream, data in payloads.items():
            if stalled:
                if not self._stall_drop:
                    self._backlog.setdefault(stream, []).append(data)
                continue
            backlog = self._backlog.pop(stream, [])
            self.frames_sent[stream] += 1 + len(backlog)
            if backlog:
                data = b"".join(backlog) + data
            drop = self._corrupt.pop(stream, 0)
            if drop:
                data = data[drop:]
            short = self._short_write == stream
            if short:
                data = data[: len(data) // 2 + 5]
            for client in [c for c in self._clients if c.stream == stream]:
                self._send(client, data)
            if short:
                self._short_write = None
                self.close_connections()
                return
