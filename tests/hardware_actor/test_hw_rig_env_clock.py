"""RigEnv on a manual clock: its fixed-rate periods, the stale-mocap and e-stop trips and the check of the
mocap's clock in exact rig time, whatever the machine's load. The mocap is a 100 Hz stream of a MAV hanging
still that the test can stop or stamp at another rate; the serial link is a stand-in that logs each
command with its rig time (the guard is test_hw_link_guard.py's)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from envs.mav.config import MavConfig
from hardware_actor.mocap.udp_source import Received
from hardware_actor.mocap.wire import MocapFrame
from hardware_actor.rig_env import RigClockMismatch, RigEnv
from tests.hardware_actor.manual_clock import ManualClock

IDLE = (1100, 1100, 1500, 1500)
ROOM = MavConfig().room
MIDDLE = ((np.asarray(ROOM.box_min_m) + np.asarray(ROOM.box_max_m)) / 2).tolist()
HANGING = (*MIDDLE, 0.0, 0.0, 0.0, 1.0, *([0.0] * 12))  # level and at rest, mid-room
MOCAP_PERIOD_S = 0.01


class Mocap:
    """A 100 Hz stream on ``clock`` that stops at ``stopped_at``; a frame arriving at ``t`` is stamped
    ``stamp(t)`` (by default ``t``: the stream's clock is the rig's)."""

    def __init__(self, clock: ManualClock, stamp: Callable[[float], float] = lambda t: t) -> None:
        self.clock, self.stamp, self.stopped_at = clock, stamp, math.inf

    def latest(self) -> Received:
        k = math.floor(min(self.clock.now(), self.stopped_at) / MOCAP_PERIOD_S)
        return Received(MocapFrame(k, self.stamp(k * MOCAP_PERIOD_S), HANGING), k * MOCAP_PERIOD_S)


class Link:
    """The serial link as RigEnv uses it, armed and fault-free; ``sent`` logs (rig time, PPM)."""

    fault = None

    def __init__(self, clock: ManualClock) -> None:
        self.clock, self.sent = clock, []

    def attach(self, *, estop: Callable[[], bool], control_period_s: float) -> None:
        pass

    def rearm(self, timeout_s: float) -> bool:
        return True

    def command(self, ppm: tuple[int, int, int, int]) -> int:
        self.sent.append((self.clock.now(), ppm))
        return len(self.sent)


def unreset_rig(
    control_hz: float, clock: ManualClock, stamp: Callable[[float], float] = lambda t: t,
    estop: Callable[[], bool] = lambda: False,
) -> tuple[Mocap, Link, RigEnv]:  # fmt: skip
    """The env on ``clock`` before its first reset (the check of the mocap's clock still to come)."""
    mocap, link = Mocap(clock, stamp), Link(clock)
    env = RigEnv(
        "tether/MAV-StringClimb-v0", link, mocap, config=MavConfig(control_hz=control_hz), fences=(),
        confirm=lambda: True, estop=estop, max_episode_steps=50, clock=clock,
    )  # fmt: skip
    return mocap, link, env


def rig(
    control_hz: float, clock: ManualClock | None = None, estop: Callable[[], bool] = lambda: False
) -> tuple[ManualClock, Mocap, Link, RigEnv]:
    """The env on a manual clock, reset: the mocap's clock checked, the episode under way."""
    clock = clock or ManualClock()
    mocap, link, env = unreset_rig(control_hz, clock, estop=estop)
    _, info = env.reset()
    assert info["safety"] is None and env.clock_checked  # the stream's stamps run at the clock's rate
    return clock, mocap, link, env


@pytest.mark.parametrize("control_hz", [5.0, 20.0])
def test_stopped_mocap_trips_after_more_than_100_ms_and_within_100_ms_plus_one_period(
    control_hz: float,
) -> None:
    clock, mocap, link, env = rig(control_hz)
    clock.sleep(0.013)  # the stream stops off the control period's phase
    mocap.stopped_at = clock.now()
    last_frame = mocap.latest().received_at
    for _ in range(10):
        _, _, terminated, truncated, info = env.step(np.zeros(4))
        if terminated or truncated:
            break
    assert info["safety"] == "stale_mocap" and truncated and not terminated
    tripped_at = next(t for t, ppm in link.sent if t > mocap.stopped_at and ppm == IDLE)
    assert 0.1 < tripped_at - last_frame <= 0.1 + env.period  # not on 100 ms of silence; not a period late
    assert info["mocap_age_s"] == pytest.approx(tripped_at - last_frame)
    assert all(ppm != IDLE for t, ppm in link.sent if mocap.stopped_at < t < tripped_at)  # flew until then


def test_each_step_ends_one_period_after_the_last_and_a_late_one_reports_its_overrun() -> None:
    clock, _, _, env = rig(20.0)
    ends, overruns = [], []
    for k in range(6):
        if k == 1:
            clock.sleep(0.01)  # a policy that took 10 ms: the step still ends on its tick
        if k == 3:
            clock.sleep(env.period + 0.02)  # one that took a period and 20 ms
        _, _, _, _, info = env.step(np.zeros(4))
        ends.append(clock.now())
        overruns.append(info["overrun_s"])
    assert overruns[:3] == [0.0] * 3 and overruns[4:] == [0.0] * 2
    assert overruns[3] == pytest.approx(0.02)
    periods = np.diff(ends)
    np.testing.assert_allclose(periods[[0, 1, 3, 4]], env.period)  # on the fixed-rate clock's ticks
    assert periods[2] == pytest.approx(env.period + 0.02)  # the late step: re-based, not caught up


def test_an_estop_raised_mid_period_ends_the_step_in_flight_at_its_tick() -> None:
    """The e-stop is checked at the end of every period: the step during which it was raised is the
    episode's last (truncated), its idle sent at that step's tick, not a step later."""
    clock, raised_at = ManualClock(), [math.inf]
    _, _, link, env = rig(5.0, clock, estop=lambda: clock.now() >= raised_at[0])
    env.step(np.zeros(4))
    start = clock.now()
    raised_at[0] = start + 0.013  # just after this step's command went out: a whole period before its tick
    _, _, terminated, truncated, info = env.step(np.zeros(4))
    assert (terminated, truncated, info["safety"]) == (False, True, "estop")
    idle_at = next(t for t, ppm in link.sent if t >= raised_at[0] and ppm == IDLE)
    assert idle_at == pytest.approx(start + env.period)  # at the tick of the period the stop fell in
    assert all(ppm != IDLE for t, ppm in link.sent if start <= t < raised_at[0])  # flying until the stop


def test_one_slow_window_at_the_start_does_not_stop_the_rig_but_a_lasting_mismatch_does() -> None:
    """Before the first episode the env compares the mocap stamps with its clock over 1 rig second, with
    the motors idle. Stamps that advance 0.5 s per rig second for the first second only (a starved start)
    pass on the second window; stamps at 0.5 s per second throughout (another time scale) are refused
    with both windows' rates named, and the motors never leave idle."""
    clock = ManualClock()
    start = clock.now()
    _, _, env = unreset_rig(5.0, clock, stamp=lambda t: t - 0.5 * min(t - start, 1.0))
    _, info = env.reset()
    assert env.clock_checked and info["safety"] is None
    clock = ManualClock()
    _, link, env = unreset_rig(5.0, clock, stamp=lambda t: 0.5 * t)
    with pytest.raises(RigClockMismatch, match=r"0\.50 then 0\.50 s per second"):
        env.reset()
    assert not env.clock_checked and link.sent and {ppm for _, ppm in link.sent} == {IDLE}


def test_an_env_refuses_a_mocap_source_on_another_clock_before_it_touches_the_link() -> None:
    """The mocap's age is the env's clock less the source's arrival stamps: on a slower source clock a
    stream that stopped would never read as stale."""
    env_clock, source_clock = ManualClock(), ManualClock()
    link = Link(env_clock)
    with pytest.raises(ValueError, match=r"stamps arrivals on .* give both the same clock"):
        RigEnv("tether/MAV-StringClimb-v0", link, Mocap(source_clock), confirm=lambda: True, clock=env_clock)
    assert link.sent == []
