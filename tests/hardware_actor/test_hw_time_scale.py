"""The rig faster than real time: emulator and actor on one scaled clock, and the check that refuses a
mocap on another clock (what protects a real rig from an actor set faster than real time)."""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from hardware_actor.clock import RigClock
from hardware_actor.emulator.rig import EmulatorConfig, RigEmulator
from hardware_actor.mocap.udp_source import UdpMocapSource
from hardware_actor.mocap.wire import MocapFrame, encode
from hardware_actor.rig_env import RigClockMismatch, RigEnv
from hardware_actor.safety import SafetyLimits
from hardware_actor.serial_link import SerialLink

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


def test_an_episode_at_three_times_real_time_covers_the_same_rig_time_in_a_third_of_the_wall_time(
    firmware_lib: Path,
) -> None:
    parts = mocap, _, _, env = _rig(firmware_lib, SCALE, SCALE)
    try:
        env.reset()
        assert env.clock_checked
        first, t0 = mocap.latest(), time.monotonic()
        steps, done = 0, False
        while not done:
            _, _, terminated, truncated, info = env.step(THROTTLE_DOWN)
            steps, done = steps + 1, terminated or truncated
        wall, last = time.monotonic() - t0, mocap.latest()
        assert steps == 15 and info["safety"] is None  # 3 rig seconds at 5 Hz, nothing tripped
        rig_s = last.frame.stamp - first.frame.stamp  # the emulator's own clock, in its stamps
        assert rig_s == pytest.approx(steps * env.period, rel=0.2)
        assert wall < steps * env.period / 2  # real time would take 3 s
    finally:
        _close(*parts)


def test_the_firmware_watchdog_counts_rig_milliseconds(firmware_lib: Path, wait_until) -> None:
    parts = _, emu, link, _ = _rig(firmware_lib, SCALE, SCALE)
    try:
        assert link.rearm()
        ack = link.wait_ack(link.command((1500, 1500, 1500, 1500)), timeout_s=1.0)
        assert ack is not None and not ack.failsafe
        emu.arduino.cut.set()
        last_frame_at = emu.arduino.accepted[-1][0]  # wall time the firmware took the last command
        wait_until(lambda: emu.arduino.channels()[1], timeout=1.0)
        rig_s = (time.monotonic() - last_frame_at) * SCALE
        assert 0.25 <= rig_s <= 0.6  # the 300 ms watchdog (as the 1 x test), 100 ms of wall time here
        assert emu.arduino.channels()[0] == IDLE
    finally:
        _close(*parts)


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


def _stream(
    address: tuple[str, int], values: tuple[float, ...], rate: Callable[[float], float], stop: threading.Event
) -> None:
    """Send mocap frames at 100 Hz whose stamps advance ``rate(t)`` s per wall second after t s."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        t0 = last = time.monotonic()
        stamp, seq = 0.0, 0
        while not stop.is_set():
            now = time.monotonic()
            stamp, last, seq = stamp + rate(now - t0) * (now - last), now, seq + 1
            sock.sendto(encode(MocapFrame(seq, stamp, values)), address)
            stop.wait(0.01)


def test_one_slow_window_at_the_start_does_not_stop_the_rig_but_a_lasting_mismatch_does(
    firmware_lib: Path,
) -> None:
    """A mocap that lags for its first second (a starved start) passes on the second window; one that
    lags throughout is refused with both windows' rates named."""
    sink = UdpMocapSource()  # takes the emulator's own stream: only its Arduino is used here
    emu = RigEmulator(EmulatorConfig(sink.address), firmware_lib)
    link = SerialLink(emu.arduino.slave_path)
    hanging = sink.wait_for(0, timeout=5.0)
    assert hanging is not None
    try:
        for rate, refused in ((lambda t: 0.5 if t < 1.0 else 1.0, False), (lambda t: 0.5, True)):
            mocap, stop = UdpMocapSource(), threading.Event()
            sender = threading.Thread(target=_stream, args=(mocap.address, hanging.frame.values, rate, stop))
            sender.start()
            env = RigEnv("tether/MAV-StringClimb-v0", link, mocap, confirm=lambda: True, max_episode_steps=5)
            try:
                assert mocap.wait_for(0, timeout=5.0) is not None
                if refused:
                    with pytest.raises(RigClockMismatch, match=r"0\.5\d then 0\.5\d s per second"):
                        env.reset()
                    assert emu.arduino.channels()[0] == IDLE and not env.clock_checked
                else:
                    env.reset()
                    assert env.clock_checked
            finally:
                stop.set()
                sender.join()
                mocap.close()
    finally:
        link.close()
        emu.close()
        sink.close()


def test_a_clock_refuses_a_time_scale_that_is_not_a_positive_number() -> None:
    with pytest.raises(ValueError, match="time_scale"):
        RigClock(0.0)
    with pytest.raises(ValueError, match="time_scale"):
        RigClock(float("nan"))
