"""The serial link against a scripted Arduino on a pty: what the guard and re-arm do before, during and
after telemetry (the firmware itself is tested in test_hw_firmware.py and test_hw_simavr.py)."""

from __future__ import annotations

import os
import threading
import tty
from collections.abc import Iterator

import pytest

from hardware_actor.serial_link import SerialLink
from hardware_actor.serial_protocol import (
    FLAG_EVER_VALID,
    CommandFrame,
    FrameDecoder,
    Telemetry,
    encode_telemetry,
)

IDLE = (1100, 1100, 1500, 1500)


class ScriptedArduino:
    """Reads command frames on a pty's master side; once ``talking`` is set, reports every 20 ms the last
    frame it took, out of failsafe (as the firmware after an idle re-arm frame)."""

    def __init__(self) -> None:
        self.master, slave = os.openpty()
        tty.setraw(slave)
        self.slave_path = os.ttyname(slave)
        self._slave = slave
        self.talking, self.stop = threading.Event(), threading.Event()
        self.taken: list[CommandFrame] = []
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        decoder = FrameDecoder()
        os.set_blocking(self.master, False)
        while not self.stop.wait(0.02):
            try:
                data = os.read(self.master, 4096)
            except BlockingIOError:
                data = b""
            self.taken += [f for f in decoder.feed(data) if isinstance(f, CommandFrame)]
            if self.talking.is_set() and self.taken:
                last = self.taken[-1]
                os.write(self.master, encode_telemetry(Telemetry(last.seq, last.ppm, FLAG_EVER_VALID, 0)))

    def close(self) -> None:
        """Stop the board (joined: every frame it read is in ``taken``) and close the pty; idempotent."""
        if self.master >= 0:
            self.stop.set()
            self._thread.join(timeout=1.0)
            os.close(self.master)
            os.close(self._slave)
            self.master = -1


@pytest.fixture
def arduino() -> Iterator[ScriptedArduino]:
    board = ScriptedArduino()
    yield board
    board.close()


def test_a_rearm_before_the_first_telemetry_waits_for_it_instead_of_tripping_on_its_absence(
    arduino: ScriptedArduino,
) -> None:
    link = SerialLink(arduino.slave_path)
    try:
        threading.Timer(0.2, arduino.talking.set).start()  # the board's first report comes 0.2 s late
        assert link.rearm(timeout_s=1.0)
        assert link.fault is None and link.faults == {}  # no telemetry_lost on the way
        assert link.latest() is not None and link.latest().ppm == IDLE  # armed from idle
    finally:
        link.close()


def test_a_rearm_without_any_telemetry_stays_latched_and_sends_only_idle(arduino: ScriptedArduino) -> None:
    link = SerialLink(arduino.slave_path)
    try:
        assert not link.rearm(timeout_s=0.3)
        assert link.fault == "not_armed"  # still latched, with the reason it never left
        link.command((1900, 1900, 1500, 1500))  # a latched link sends idle in its place
        link.close()
        arduino.close()
        assert arduino.taken and {f.ppm for f in arduino.taken} == {IDLE}
    finally:
        link.close()
