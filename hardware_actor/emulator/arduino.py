"""The Arduino stand-in: a pty pair whose far end runs the real firmware core (ctypes) and its watchdog."""

from __future__ import annotations

import os
import select
import threading
import time
import tty
from collections import deque
from dataclasses import dataclass
from pathlib import Path

from hardware_actor.clock import REAL_TIME, Clock
from hardware_actor.firmware.host import FirmwareCore
from hardware_actor.serial_protocol import FRAME_LEN, SYNC, TYPE_COMMAND

TELEMETRY_PERIOD_S = 0.05  # main_avr.c TELEMETRY_PERIOD_MS
POLL_S = 0.002  # rig seconds between firmware ticks when no byte arrives (at least 1 ms of wall time)
COMMAND_LEN = FRAME_LEN[TYPE_COMMAND]
PPM = tuple[int, int, int, int]


@dataclass(frozen=True)
class PpmSample:
    """The firmware's output from rig time ``t`` (s) on: the PPM and whether it is the failsafe."""

    t: float
    ppm: PPM
    failsafe: bool


class EmulatedArduino:
    """Reads command frames from the pty master as the firmware's main loop does, answers telemetry.

    ``slave_path`` is what the actor opens with pyserial. Faults: ``cut`` drops every byte both ways (a
    pulled cable: the firmware's watchdog fails safe after 300 ms, the laptop hears no telemetry);
    :meth:`lose_frames` makes the next ``n`` command frames vanish on the line. ``accepted`` logs
    ``(time.monotonic(), seq)`` of the latest applied command frames (the PPM-out instant, for latency
    measurements); ``trace`` every change of the output, in rig time (the fault matrix checks it against
    the action envelope). The firmware's millisecond clock and the telemetry period run on ``clock``.
    """

    def __init__(self, firmware_lib: Path, clock: Clock = REAL_TIME) -> None:
        self.core = FirmwareCore(firmware_lib)
        self.clock = clock
        self._master, slave = os.openpty()
        tty.setraw(slave)
        self.slave_path = os.ttyname(slave)
        self._slave = slave
        self.cut = threading.Event()
        self.accepted: deque[tuple[float, int]] = deque(maxlen=4096)
        self.trace: deque[PpmSample] = deque(maxlen=1 << 17)
        self.frames_lost = 0
        self._lose, self._line = 0, bytearray()
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._t0 = clock.now()
        self._record()
        self._thread = threading.Thread(target=self._run, name="emulated-arduino", daemon=True)
        self._thread.start()

    def now_ms(self) -> int:
        """The firmware's millisecond clock."""
        return int((self.clock.now() - self._t0) * 1000)

    def channels(self) -> tuple[PPM, bool]:
        """The PPM the firmware outputs now and whether it is in failsafe."""
        with self._lock:
            self._tick(self.now_ms())
            return self.core.channels, self.core.failsafe

    def lose_frames(self, n: int) -> None:
        """Make the next ``n`` command frames from the laptop vanish on the line (noise, a loose plug)."""
        with self._lock:
            self._lose += n

    def trace_since(self, t: float) -> list[PpmSample]:
        """The output from rig time ``t`` on: the sample in force at ``t``, then every change."""
        with self._lock:
            before = [s for s in self.trace if s.t <= t][-1:]
            return before + [s for s in self.trace if s.t > t]

    def close(self) -> None:
        """Stop the loop and close both pty ends."""
        self._stop.set()
        self._thread.join(timeout=1.0)
        os.close(self._master)
        os.close(self._slave)

    def _record(self) -> None:
        ppm, failsafe = self.core.channels, self.core.failsafe
        if not self.trace or (self.trace[-1].ppm, self.trace[-1].failsafe) != (ppm, failsafe):
            self.trace.append(PpmSample(self.clock.now(), ppm, failsafe))

    def _tick(self, now_ms: int) -> None:
        self.core.tick(now_ms)
        self._record()

    def _filter(self, data: bytes) -> bytes:
        """``data`` less the command frames being lost (the laptop writes whole frames)."""
        if not self._lose and not self._line:
            return data
        self._line += data
        out = bytearray()
        while self._lose and len(self._line) >= COMMAND_LEN:
            start = self._line.find(SYNC)
            if start < 0:
                break
            out += self._line[:start]
            del self._line[: start + COMMAND_LEN]
            self._lose -= 1
            self.frames_lost += 1
        if not self._lose:
            out += self._line
            self._line.clear()
        return bytes(out)

    def _run(self) -> None:
        last_report, poll = 0.0, max(0.001, self.clock.wall(POLL_S))
        while not self._stop.is_set():
            ready, _, _ = select.select([self._master], [], [], poll)
            data = os.read(self._master, 256) if ready else b""
            with self._lock:
                now = self.now_ms()
                refused = self.core.refused
                data = b"" if self.cut.is_set() else self._filter(data)
                applied = self.core.feed(data, now)
                if applied:
                    self.accepted.append((time.monotonic(), self.core.last_seq))
                self._tick(now)
                due = self.clock.now() - last_report >= TELEMETRY_PERIOD_S
                valid = applied or self.core.refused != refused
                telemetry = self.core.telemetry() if (valid or due) and not self.cut.is_set() else b""
            if telemetry:
                os.write(self._master, telemetry)
                last_report = self.clock.now()
