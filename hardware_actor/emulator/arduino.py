"""The Arduino stand-in: a pty pair whose far end runs the real firmware core (ctypes) and its watchdog."""

from __future__ import annotations

import os
import select
import threading
import time
import tty
from collections import deque
from pathlib import Path

from hardware_actor.clock import REAL_TIME, RigClock
from hardware_actor.firmware.host import FirmwareCore

TELEMETRY_PERIOD_S = 0.1
POLL_S = 0.005  # rig seconds between firmware ticks when no byte arrives (at least 1 ms of wall time)


class EmulatedArduino:
    """Reads command frames from the pty master as the firmware's main loop does, answers telemetry.

    ``slave_path`` is what the actor opens with pyserial. ``cut`` drops every byte (a pulled cable): the
    firmware's own watchdog then fails safe after 300 ms. ``accepted`` logs ``(time.monotonic(), seq)`` of
    the latest valid command frames (the PPM-out instant, for latency measurements). The firmware's
    millisecond clock and the telemetry period run on ``clock`` (rig time).
    """

    def __init__(self, firmware_lib: Path, clock: RigClock = REAL_TIME) -> None:
        self.core = FirmwareCore(firmware_lib)
        self.clock = clock
        self._master, slave = os.openpty()
        tty.setraw(slave)
        self.slave_path = os.ttyname(slave)
        self._slave = slave
        self.cut = threading.Event()
        self.accepted: deque[tuple[float, int]] = deque(maxlen=4096)
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._t0 = clock.now()
        self._thread = threading.Thread(target=self._run, name="emulated-arduino", daemon=True)
        self._thread.start()

    def now_ms(self) -> int:
        """The firmware's millisecond clock."""
        return int((self.clock.now() - self._t0) * 1000)

    def channels(self) -> tuple[tuple[int, int, int, int], bool]:
        """The PPM the firmware outputs now and whether it is in failsafe."""
        with self._lock:
            failsafe = self.core.tick(self.now_ms())
            return self.core.channels, failsafe

    def close(self) -> None:
        """Stop the loop and close both pty ends."""
        self._stop.set()
        self._thread.join(timeout=1.0)
        os.close(self._master)
        os.close(self._slave)

    def _run(self) -> None:
        last_report, poll = 0.0, max(0.001, self.clock.wall(POLL_S))
        while not self._stop.is_set():
            ready, _, _ = select.select([self._master], [], [], poll)
            data = os.read(self._master, 256) if ready else b""
            with self._lock:
                now = self.now_ms()
                valid = 0 if self.cut.is_set() else self.core.feed(data, now)
                if valid:
                    self.accepted.append((time.monotonic(), self.core.last_seq))
                self.core.tick(now)
                due = self.clock.now() - last_report >= TELEMETRY_PERIOD_S
                telemetry = self.core.telemetry() if (valid or due) and not self.cut.is_set() else b""
            if telemetry:
                os.write(self._master, telemetry)
                last_report = self.clock.now()
