"""The laptop end of the serial link and its guard: keepalive, telemetry watch, latched faults.

One thread (the guard) owns the port's reading side and the keepalive. Whatever the control rate, it
re-sends the current setpoint every ``1 / keepalive_hz`` rig seconds, so no single lost frame, and no stall
of the control loop shorter than the firmware's watchdog less one keepalive period, ever trips the
firmware. It reads every telemetry frame and latches a fault, after which only idle is sent, when:

- ``link_failsafe``: the firmware reports failsafe since it was armed (its watchdog expired, or it
  rebooted; a report from before the re-arm does not count);
- ``link_refused``: the firmware refused a frame (an old sequence number);
- ``telemetry_lost``: no telemetry for more than ``telemetry_timeout_s`` (a cut cable);
- ``serial_lost``: the port refused a write (the USB adapter is gone);
- ``control_stalled``: a setpoint other than idle is older than ``max_setpoint_age_s`` (the control loop
  hung while the keepalive would have held its last command);
- ``estop``: the e-stop callable is raised (polled every keepalive period, so a stop reaches the PPM
  within one keepalive period, whatever the control loop does).

The link starts latched (``not_armed``); :meth:`rearm` waits for live telemetry (a re-arm before the
firmware's first report would trip ``telemetry_lost`` at once) and clears the latch from idle once the
firmware acknowledges an idle frame out of failsafe (the firmware's own latch is released only by a
frame at its failsafe pose). Times are rig seconds (:class:`hardware_actor.clock.Clock`); each turn of
the guard is one :meth:`SerialLink.poll`, so a test can step it on a clock it advances by hand.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable

import serial

from hardware_actor.clock import REAL_TIME, Clock
from hardware_actor.serial_protocol import (
    FLAG_EVER_VALID,
    TYPE_TELEMETRY,
    FrameDecoder,
    Telemetry,
    encode_command,
)

log = logging.getLogger(__name__)
PPM = tuple[int, int, int, int]
IDLE: PPM = (1100, 1100, 1500, 1500)
FIRMWARE_WATCHDOG_S = 0.3  # rig_core.h RIG_WATCHDOG_MS
TELEMETRY_TIMEOUT_S = 0.1  # the firmware reports every 50 ms: two missed reports is a silent link
NOT_ARMED = "not_armed"


def seq_not_before(seq: int, ref: int) -> bool:
    """Whether u16 ``seq`` is ``ref`` or newer (wrap-aware, as the firmware compares them)."""
    return (seq - ref) & 0xFFFF < 0x8000


class SerialLink:
    """Owns the port (``url``: a device path, a pty, or any pyserial URL such as ``loop://``).

    ``idle`` is the firmware's failsafe pose (its re-arm frame); ``estop`` is polled by the guard.
    ``guard`` False starts no guard thread: the caller steps :meth:`poll` itself.
    """

    def __init__(
        self, url: str, *, clock: Clock = REAL_TIME, idle: PPM = IDLE, keepalive_hz: float = 50.0,
        telemetry_timeout_s: float = TELEMETRY_TIMEOUT_S, max_setpoint_age_s: float = 0.5,
        estop: Callable[[], bool] = lambda: False, baudrate: int = 115200, guard: bool = True,
    ) -> None:  # fmt: skip
        self.port = serial.serial_for_url(url, baudrate=baudrate, timeout=0)
        self.clock, self.idle = clock, idle
        self.keepalive_s = 1.0 / keepalive_hz
        self.telemetry_timeout_s, self.max_setpoint_age_s = telemetry_timeout_s, max_setpoint_age_s
        self.estop = estop
        self.decoder = FrameDecoder(accept=frozenset({TYPE_TELEMETRY}))
        self.fault: str | None = NOT_ARMED
        self.faults: dict[str, int] = {}
        self.frames_sent = 0
        self._seq = 0
        self._armed_seq = 0
        self._setpoint, self._setpoint_at = idle, clock.now()
        self._sent_at = float("-inf")
        self._latest: Telemetry | None = None
        self._telemetry_at = float("-inf")
        self._lock = threading.Lock()
        self._cond = threading.Condition(self._lock)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._guard, name="serial-guard", daemon=True)
        if guard:
            self._thread.start()

    @property
    def keepalive_period_s(self) -> float:
        """Rig seconds between two frames when the setpoint does not change."""
        return self.keepalive_s

    def attach(self, *, estop: Callable[[], bool], control_period_s: float) -> None:
        """Set the e-stop the guard polls and the control loop's period: a setpoint older than one period
        plus the firmware's watchdog less one keepalive period counts as a stalled control loop."""
        with self._lock:
            self.estop = estop
            self.max_setpoint_age_s = control_period_s + FIRMWARE_WATCHDOG_S - self.keepalive_s

    def command(self, ppm: PPM) -> int:
        """Make ``ppm`` the setpoint and send it now (idle instead while a fault is latched); returns the
        frame's sequence number."""
        a, b, c, d = (int(v) for v in ppm)
        with self._lock:
            self._setpoint, self._setpoint_at = (a, b, c, d), self.clock.now()
            return self._send_locked()

    def latest(self) -> Telemetry | None:
        """The newest telemetry frame, or None before the first."""
        with self._lock:
            return self._latest

    def wait_ack(self, seq: int, timeout_s: float) -> Telemetry | None:
        """Telemetry that applied ``seq`` or a later frame (wrap-aware), or None after ``timeout_s`` rig s."""
        with self._cond:
            ok = self._cond.wait_for(
                lambda: self._latest is not None and seq_not_before(self._latest.last_seq, seq),
                self.clock.wall(timeout_s),
            )
            return self._latest if ok else None

    def rearm(self, timeout_s: float = 1.0) -> bool:
        """Clear the latch from idle: wait for live telemetry, send idle and wait (``timeout_s`` rig seconds
        in all) until the firmware acknowledges it out of failsafe. Returns False (still latched, with the
        reason) if it does not in time, or at once while the e-stop is raised."""
        with self._cond:
            if self.estop():
                self._latch("estop")
                return False
            deadline = self.clock.now() + timeout_s
            if not self._cond.wait_for(self._telemetry_live, self.clock.wall(timeout_s)):
                return False  # no live link to re-arm (none yet, or a cut cable): stays latched
            self.fault, self._setpoint, self._setpoint_at = None, self.idle, self.clock.now()
            seq = self._armed_seq = self._send_locked()
            ok = self._cond.wait_for(
                lambda: self.fault is None and self._acked(seq),
                self.clock.wall(deadline - self.clock.now()),
            )
            if not ok and self.fault is None:
                self._latch(NOT_ARMED)
            return ok

    def close(self) -> None:
        """Send idle, stop the guard and close the port (the firmware's watchdog then holds failsafe)."""
        with self._lock:
            self._latch("closed")
            self._send_locked()
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=1.0)
        self.port.close()

    def _telemetry_live(self) -> bool:
        return self.clock.now() - self._telemetry_at <= self.telemetry_timeout_s

    def _acked(self, seq: int) -> bool:
        t = self._latest
        return t is not None and not t.failsafe and seq_not_before(t.last_seq, seq)

    def _latch(self, reason: str) -> None:
        """Hold idle from now on (the first reason stays until :meth:`rearm`)."""
        if self.fault is None:
            self.fault = reason
            self.faults[reason] = self.faults.get(reason, 0) + 1
            log.warning("serial link fault: %s -> idle", reason)
            self._cond.notify_all()

    def _send_locked(self) -> int:
        self._seq = (self._seq + 1) & 0xFFFF
        ppm = self._setpoint if self.fault is None else self.idle
        try:
            self.port.write(encode_command(self._seq, ppm))
        except (serial.SerialException, OSError):  # the port is gone (a pulled USB cable)
            self._latch("serial_lost")
        self._sent_at = self.clock.now()
        self.frames_sent += 1
        return self._seq

    def _read_locked(self) -> None:
        try:
            data = self.port.read(4096)
        except (serial.SerialException, OSError, TypeError):
            return
        for frame in self.decoder.feed(data):
            if not isinstance(frame, Telemetry):
                continue
            previous, self._latest = self._latest, frame
            self._telemetry_at = self.clock.now()
            if previous is None and not seq_not_before(self._seq, frame.last_seq):
                self._seq = frame.last_seq  # continue the firmware's numbering (a laptop restart)
            elif previous is not None and self.fault is None:
                self._check_locked(previous, frame)
            self._cond.notify_all()

    def _check_locked(self, previous: Telemetry, frame: Telemetry) -> None:
        rebooted = not frame.flags & FLAG_EVER_VALID
        if frame.failsafe and (rebooted or seq_not_before(frame.last_seq, self._armed_seq)):
            self._latch("link_failsafe")
        elif frame.refused != previous.refused:
            self._latch("link_refused")

    def _watch_locked(self) -> None:
        now = self.clock.now()
        if self.estop():
            self._latch("estop")
        elif now - self._telemetry_at > self.telemetry_timeout_s:
            self._latch("telemetry_lost")
        elif self._setpoint != self.idle and now - self._setpoint_at > self.max_setpoint_age_s:
            self._latch("control_stalled")

    def poll(self) -> float:
        """One turn of the guard: read the telemetry, latch a fault if one is due, send the keepalive if
        one is due; returns the rig seconds to wait before the next turn."""
        with self._lock:
            self._read_locked()
            if self.fault is None:
                self._watch_locked()
            if self.clock.now() - self._sent_at >= self.keepalive_s:
                self._send_locked()
            wait = self._sent_at + self.keepalive_s - self.clock.now()
        return min(max(wait, 0.0), self.keepalive_s / 4)

    def _guard(self) -> None:
        while not self._stop.is_set():
            self.clock.sleep(self.poll())
