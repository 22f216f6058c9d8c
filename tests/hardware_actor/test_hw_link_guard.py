"""The serial link's guard on a manual clock: each turn (``SerialLink.poll``) stepped as its thread steps
it, so the rig time of every trip and keepalive is exact, whatever the machine's load. The far end is a
``loop://`` port: the test reads the link's command frames off it and writes the board's telemetry in."""

from __future__ import annotations

import itertools
import threading
import time
from collections.abc import Iterator

import pytest

from hardware_actor.serial_link import SerialLink
from hardware_actor.serial_protocol import (
    FLAG_EVER_VALID,
    FLAG_FAILSAFE,
    TYPE_COMMAND,
    CommandFrame,
    FrameDecoder,
    Telemetry,
    encode_telemetry,
)
from tests.hardware_actor.manual_clock import ManualClock

IDLE = (1100, 1100, 1500, 1500)
FLY = (1500, 1500, 1500, 1500)


class Board:
    """The link on a manual clock with no guard thread, and the board at the far end of its port."""

    def __init__(self) -> None:
        self.clock = ManualClock()
        self.link = SerialLink("loop://", clock=self.clock, guard=False)
        self.sent: list[tuple[float, CommandFrame]] = []  # (rig time read off the line, frame)
        self._decoder = FrameDecoder(accept=frozenset({TYPE_COMMAND}))
        self._telemetry = b""  # written onto the line at the next turn, after the commands are read off

    def drain(self) -> list[CommandFrame]:
        """The command frames the link wrote since the last drain (before its own read consumes them)."""
        frames = [f for f in self._decoder.feed(self.link.port.read(4096)) if isinstance(f, CommandFrame)]
        self.sent += [(self.clock.now(), f) for f in frames]
        return frames

    def report(self, failsafe: bool = False) -> None:
        """One telemetry frame acknowledging the last command the link wrote, read at the next turn."""
        self.drain()
        seq, ppm = (self.sent[-1][1].seq, self.sent[-1][1].ppm) if self.sent else (0, IDLE)
        flags = FLAG_EVER_VALID | (FLAG_FAILSAFE if failsafe else 0)
        self._telemetry += encode_telemetry(Telemetry(seq, ppm, flags, 0))

    def turn(self) -> float:
        """One guard turn now; returns the rig seconds it asks to sleep."""
        self.drain()
        self.link.port.write(self._telemetry)
        self._telemetry = b""
        wait = self.link.poll()
        self.drain()
        return wait

    def run(self, until: float, report_every: float | None = None) -> float | None:
        """Step the guard as its thread does (turn, sleep what it asks) until rig time ``until``, the board
        reporting every ``report_every`` s; returns the rig time of the turn that latched a fault, if any."""
        next_report, tripped_at = self.clock.now(), None
        while self.clock.now() < until:
            if report_every is not None and self.clock.now() >= next_report:
                self.report()
                next_report += report_every
            wait = self.turn()
            assert wait > 0, "the guard asks for no sleep: its thread would spin"
            if tripped_at is None and self.link.fault is not None:
                tripped_at = self.clock.now()
            self.clock.sleep(wait)
        return tripped_at

    def arm(self) -> None:
        """Re-arm the link from idle as the firmware does: alive in failsafe, then acknowledging idle."""
        self.report(failsafe=True)
        self.turn()
        armed: list[bool] = []
        rearm = threading.Thread(target=lambda: armed.append(self.link.rearm(timeout_s=5.0)))
        rearm.start()
        deadline = time.monotonic() + 5.0
        while not self.drain():  # the re-arm frame (a bounded wait for the other thread, not a timing)
            assert time.monotonic() < deadline, "the link sent no re-arm frame"
        self.report()
        self.turn()
        rearm.join(timeout=5.0)
        assert armed == [True] and self.link.fault is None


@pytest.fixture
def board() -> Iterator[Board]:
    b = Board()
    b.arm()
    yield b
    b.link.close()


def test_telemetry_lost_trips_after_more_than_100_ms_of_silence_and_not_before(board: Board) -> None:
    board.clock.sleep(0.0123)  # off the keepalive's phase: the guard must turn between keepalives too
    board.report()
    board.turn()
    silent_from = board.clock.now()  # the last report
    tripped_at = board.run(until=silent_from + 1.0)
    assert board.link.fault == "telemetry_lost"
    assert tripped_at is not None
    assert 0.1 < tripped_at - silent_from <= 0.1 + board.link.keepalive_period_s / 4  # within a guard turn


def test_a_board_reporting_every_50_ms_never_trips_telemetry_lost(board: Board) -> None:
    assert board.run(until=board.clock.now() + 2.0, report_every=0.05) is None
    assert board.link.fault is None and board.link.faults == {}


def test_the_keepalive_resends_the_setpoint_every_20_ms_of_rig_time(board: Board) -> None:
    board.link.command(FLY)
    start = board.clock.now()
    board.run(until=start + 0.21, report_every=0.05)
    times = [t - start for t, f in board.sent if f.ppm == FLY]
    assert len(times) == 11  # the command and a keepalive at each 20 ms up to 200
    gaps = [b - a for a, b in itertools.pairwise(times)]
    assert all(0.02 <= g <= 0.02 + board.link.keepalive_period_s / 4 for g in gaps), gaps
    seqs = [f.seq for _, f in board.sent if f.ppm == FLY]
    assert seqs == sorted(set(seqs))  # every keepalive a new frame: no single lost one matters


def test_a_held_setpoint_trips_control_stalled_after_the_period_plus_the_watchdog_less_a_keepalive(
    board: Board,
) -> None:
    board.link.attach(estop=lambda: False, control_period_s=0.2)  # stalled after 0.2 + 0.3 - 0.02 s
    board.link.command(FLY)
    commanded_at = board.clock.now()
    tripped_at = board.run(until=commanded_at + 2.0, report_every=0.05)
    assert board.link.fault == "control_stalled" and tripped_at is not None
    assert 0.48 < tripped_at - commanded_at <= 0.48 + board.link.keepalive_period_s / 4
    board.link.command(FLY)  # a latched link sends idle in its place
    board.drain()
    after = [f.ppm for t, f in board.sent if t >= tripped_at]
    assert len(after) >= 2 and set(after) == {IDLE}  # keepalives and that command: idle, all of them


def test_the_estop_reaches_the_ppm_within_one_keepalive_period(board: Board) -> None:
    stop = threading.Event()
    board.link.attach(estop=stop.is_set, control_period_s=0.2)
    board.link.command(FLY)
    board.run(until=board.clock.now() + 0.005, report_every=0.05)
    stop.set()
    raised_at = board.clock.now()
    assert board.run(until=raised_at + 1.0, report_every=0.05) is not None and board.link.fault == "estop"
    board.run(until=raised_at + 0.1, report_every=0.05)
    first_idle = next(t for t, f in board.sent if t >= raised_at and f.ppm == IDLE)
    assert first_idle - raised_at <= board.link.keepalive_period_s
    assert all(f.ppm == IDLE for t, f in board.sent if t >= first_idle)


def test_a_150_ms_freeze_of_the_laptop_trips_nothing_and_the_keepalive_resumes_at_once(board: Board) -> None:
    board.link.attach(estop=lambda: False, control_period_s=0.2)
    board.link.command(FLY)
    board.run(until=board.clock.now() + 0.1, report_every=0.05)
    for _ in range(3):  # frozen (SIGSTOP) 150 ms: no guard turn while the board's reports wait in the port
        board.clock.sleep(0.05)
        board.report()
    resumed = board.clock.now()
    assert board.run(until=resumed + 0.1, report_every=0.05) is None  # the reports read before the watch
    assert board.link.fault is None
    assert [f.ppm for t, f in board.sent if t == resumed] == [FLY]  # the overdue keepalive, on resuming
