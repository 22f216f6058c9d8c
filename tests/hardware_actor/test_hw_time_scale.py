"""The rig faster than real time: emulator and actor on one scaled clock, and the check that refuses a
mocap on another clock (what protects a real rig from an actor set faster than real time)."""

from __future__ import annotations

import os
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import hardware_actor.clock
from hardware_actor.clock import RigClock
from hardware_actor.emulator.arduino import EmulatedArduino
from hardware_actor.emulator.rig import EmulatorConfig, RigEmulator
from hardware_actor.mocap.udp_source import UdpMocapSource
from hardware_actor.rig_env import RigClockMismatch, RigEnv
from hardware_actor.safety import SafetyLimits
from hardware_actor.serial_link import SerialLink
from hardware_actor.serial_protocol import encode_command
from tests.hardware_actor.manual_clock import ManualClock

pytestmark = pytest.mark.firmware
IDLE = (1100, 1100, 1500, 1500)
THROTTLE_DOWN = np.array([-1.0, -1.0, 0.0, 0.0])  # both motors towards idle: the MAV hangs, nothing trips
SCALE = 3.0  # the world costs ~0.1 s of CPU per rig second (n=1 numpy): ~10x would take a whole core


def _rig(firmware_lib: Path, emulator_scale: float, actor_scale: float, steps: int = 15):
    clock = RigClock(actor_scale)
    mocap = UdpMocapSource(clock=clock)
    emu = RigEmulator(EmulatorConfig(mocap.address, time_scale=emulator_scale), firmware_lib)
    link = SerialLink(emu.arduino.slave_path, clock=clock)
    # stale after 0.5 rig s, not 0.1: a starved CPU must not end the episode early
    env = RigEnv(
        "tether/MAV-StringClimb-v0", link, mocap, confirm=lambda: True, max_episode_steps=steps,
        clock=clock, limits=SafetyLimits(stale_s=0.5),
    )  # fmt: skip
    assert mocap.wait_for(0, timeout=5.0) is not None
    return mocap, emu, link, env


def _close(mocap, emu, link, env) -> None:
    env.close()
    link.close()
    emu.close()
    mocap.close()


def test_an_episode_at_three_times_real_time_flies_the_emulator_and_the_actor_on_one_clock(
    firmware_lib: Path,
) -> None:
    parts = mocap, _, _, env = _rig(firmware_lib, SCALE, SCALE)
    try:
        env.reset()
        assert env.clock_checked
        first, t0 = mocap.latest(), env.clock.now()
        steps, done = 0, False
        while not done:
            _, _, terminated, truncated, info = env.step(THROTTLE_DOWN)
            steps, done = steps + 1, terminated or truncated
        flown, last = env.clock.now() - t0, mocap.latest()
        assert (steps, info["safety"]) == (15, None)  # 3 rig seconds at 5 Hz, nothing tripped
        assert flown >= (steps - 1) * env.period  # a period a step on the actor's clock (more on an overrun)
        rig_s = last.frame.stamp - first.frame.stamp  # the emulator's own clock, in its stamps
        # the emulator's clock ran at the actor's rate: the spans differ by the two frames' ages, each under
        # the 0.5 s that would have tripped stale_mocap (the wall's pace is the next test's, on the clock)
        assert rig_s == pytest.approx(flown, rel=0.2)
    finally:
        _close(*parts)


def test_a_three_times_clock_counts_three_rig_seconds_per_wall_second(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    waited: list[float | None] = []
    wall = SimpleNamespace(monotonic=lambda: 10.0, time=lambda: 1000.0, sleep=waited.append)
    monkeypatch.setattr(hardware_actor.clock, "time", wall)  # the clock's own view of the wall, only
    clock = RigClock(SCALE)
    assert (clock.now(), clock.stamp(), clock.wall(0.3)) == (30.0, 3000.0, pytest.approx(0.1))
    clock.sleep(0.3)
    clock.sleep(-1.0)  # a deadline already past: no sleep
    event = SimpleNamespace(wait=lambda timeout: waited.append(timeout) or True)
    assert clock.wait(event, 0.6) and clock.wait(event, None)
    assert waited == [pytest.approx(0.1), pytest.approx(0.2), None]


def test_the_emulated_firmware_watchdog_counts_milliseconds_of_the_rig_clock(
    firmware_lib: Path, wait_until
) -> None:
    """On a manual clock the wall barely moves: the firmware fails safe on 300 ms of rig time after the
    last frame it took, not at 299, however late the emulator's thread runs."""
    clock = ManualClock()
    arduino = EmulatedArduino(firmware_lib, clock)
    port = os.open(arduino.slave_path, os.O_RDWR | os.O_NOCTTY)
    try:
        os.write(port, encode_command(1, IDLE) + encode_command(2, (1500, 1500, 1500, 1500)))  # re-arm, fly
        wait_until(lambda: arduino.accepted and arduino.accepted[-1][1] == 2, timeout=5.0)
        arduino.cut.set()  # the cable pulled: the frame just taken is the last one
        clock.sleep(0.2995)
        assert arduino.channels() == ((1500, 1500, 1500, 1500), False)
        clock.sleep(0.001)
        assert arduino.channels() == (IDLE, True)
    finally:
        arduino.close()
        os.close(port)


@pytest.mark.parametrize(("emulator_scale", "actor_scale"), [(1.0, SCALE), (SCALE, 1.0)])
def test_an_actor_on_another_time_scale_than_its_mocap_refuses_to_fly(
    firmware_lib: Path, emulator_scale: float, actor_scale: float
) -> None:
    parts = _, emu, _, env = _rig(firmware_lib, emulator_scale, actor_scale)
    try:
        with pytest.raises(RigClockMismatch, match="different time scales"):
            env.reset()
        assert emu.arduino.channels()[0] == IDLE  # never left idle
        assert not env.clock_checked
    finally:
        _close(*parts)


def test_a_clock_refuses_a_time_scale_that_is_not_a_positive_number() -> None:
    with pytest.raises(ValueError, match="time_scale"):
        RigClock(0.0)
    with pytest.raises(ValueError, match="time_scale"):
        RigClock(float("nan"))
