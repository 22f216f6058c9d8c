"""End to end on the emulator: pty serial into the real firmware core, UDP mocap from envs.mav physics."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest
import torch

from actors.chunker import TransitionChunker
from actors.noise import ActionNoise, NoiseConfig
from actors.policy import LocalPolicy
from envs.mav.layout import QUAT, VEL
from hardware_actor.actor import HardwareActor
from hardware_actor.emulator.rig import RigEmulator
from hardware_actor.mocap.udp_source import UdpMocapSource
from hardware_actor.rig_env import RigEnv
from hardware_actor.safety import tilt_rad
from hardware_actor.serial_link import SerialLink
from hardware_actor.spool import SpoolSender, TransitionSpool
from learner.batch import PolicyWeights

pytestmark = pytest.mark.firmware
IDLE = (1100, 1100, 1500, 1500)


@pytest.fixture
def rig(emulated: tuple[RigEmulator, SerialLink, UdpMocapSource]) -> tuple[RigEmulator, RigEnv]:
    emu, link, mocap = emulated
    return emu, RigEnv("tether/MAV-StringClimb-v0", link, mocap, confirm=lambda: True, max_episode_steps=4)


def test_full_episode_through_the_hardware_actor(
    rig: tuple[RigEmulator, RigEnv], tmp_path: Path, wait_until
) -> None:
    emu, env = rig
    stored: dict[str, int] = {}
    policy = LocalPolicy(23, 4, (16,))
    newer = PolicyWeights(1, {k: v.numpy().copy() for k, v in policy.net.state_dict().items()})
    with torch.no_grad():  # the flown policy: throttle down, servos centred (plus noise): nothing can trip
        out = policy.net.net[-2]
        out.weight.zero_()
        out.bias[:] = torch.tensor([-5.0, -5.0, 0.0, 0.0])
    spool = TransitionSpool(tmp_path, "rig0")
    sender = SpoolSender(spool, lambda rec: stored.setdefault(rec.key, len(rec.batch)), retry_s=0.01)
    actor = HardwareActor(
        env, policy, ActionNoise(NoiseConfig(kind="gaussian", sigma=0.1), 1, 4, np.random.default_rng(0)),
        TransitionChunker(1, 23, 4, gamma=0.99, n_step=1, chunk_size=2, source="real", actor_id="rig0"),
        spool, sender, lambda version: newer if version < 1 else None,
    )  # fmt: skip
    report = actor.run_episode()
    assert (report.steps, report.safety, report.terminated) == (4, None, False)  # flown to its time limit
    assert math.isfinite(report.reward)
    assert report.policy_version == 0 and policy.version == 1  # refreshed between episodes only
    assert sender.drain(timeout=5.0) and sum(stored.values()) == report.steps
    wait_until(lambda: emu.arduino.channels() == (IDLE, False), timeout=1.0)  # idle after the episode
    actor.close()


def test_pulled_serial_cable_fails_safe_in_the_firmware_and_trips_the_laptop(
    rig: tuple[RigEmulator, RigEnv], wait_until
) -> None:
    """The outcome over the real pty; the 300 ms the firmware waits, in its own milliseconds, is
    test_hw_time_scale.py's (and the laptop's 100 ms, test_hw_link_guard.py's)."""
    emu, env = rig
    assert env.serial.rearm()
    ack = env.serial.wait_ack(env.serial.command((1500, 1500, 1500, 1500)), timeout_s=1.0)
    assert ack is not None and ack.ppm == (1500,) * 4 and not ack.failsafe  # telemetry over the pty
    emu.arduino.cut.set()
    wait_until(lambda: emu.arduino.channels()[1], timeout=2.0)
    assert emu.arduino.channels() == (IDLE, True)
    wait_until(lambda: env.serial.fault == "telemetry_lost", timeout=2.0)  # the laptop knows too


def test_stopped_mocap_truncates_on_stale_mocap_and_idles_the_motors(
    rig: tuple[RigEmulator, RigEnv], wait_until
) -> None:
    """The outcome on the emulator; when the trip comes, in rig time, is test_hw_rig_env_clock.py's."""
    emu, env = rig
    env.reset()
    emu.pause_mocap.set()
    for _ in range(5):
        _, _, terminated, truncated, info = env.step(np.zeros(4))
        if terminated or truncated:
            break
    assert info["safety"] == "stale_mocap"
    assert truncated and not terminated  # the sensor failed, not the MAV: the critic still bootstraps
    wait_until(lambda: emu.arduino.channels()[0] == IDLE, timeout=2.0)


def test_a_trip_on_the_mavs_own_state_is_terminal_and_a_non_finite_action_truncates(
    rig: tuple[RigEmulator, RigEnv],
) -> None:
    emu, env = rig
    env.max_episode_steps = 50
    env.reset()
    for _ in range(50):  # one wing to full power, the other to idle, servos hard over: it tumbles
        _, _, terminated, truncated, info = env.step(np.array([1.0, -1.0, 1.0, 1.0]))
        if terminated or truncated:
            break
    assert info["safety"] == "tilt"  # over 80 degrees within two commands, before it can swing out
    assert terminated and not truncated  # as the sim's crash: no bootstrap past it
    assert emu.operator_go()  # the operator stand-in hangs it still again
    env.reset()
    _, _, terminated, truncated, info = env.step(np.full(4, np.nan))
    assert info["safety"] == "nan_action" and truncated and not terminated  # the policy failed, not the MAV


def test_the_emulated_operator_hangs_a_tumbling_mav_still_without_changing_its_physics(
    emulated: tuple[RigEmulator, SerialLink, UdpMocapSource], wait_until
) -> None:
    emu, link, mocap = emulated
    params = {k: np.copy(v) for k, v in vars(emu.sim.params).items() if isinstance(v, np.ndarray)}
    assert link.rearm()
    for _ in range(8):  # one wing at full power, the other idle, servos hard over: it tumbles
        link.command((1900, 1100, 1900, 1100))  # commanded anew each 0.1 s, as a control loop does
        time.sleep(0.1)  # (a setpoint held 0.5 s without a new command is a stalled loop: idled)
    link.command(IDLE)
    moving = lambda: np.abs(np.asarray(mocap.latest().frame.values)[VEL]).max() > 1.0  # noqa: E731
    wait_until(moving, timeout=2.0)
    assert emu.operator_go()
    state = np.asarray(mocap.latest().frame.values)  # as RigEnv sees it when the episode starts
    assert tilt_rad(state[QUAT]) < np.radians(15.0) and np.abs(state[VEL]).max() < 0.2  # mocap noise
    for name, value in params.items():  # the same MAV: no new draw of its parameters
        np.testing.assert_array_equal(getattr(emu.sim.params, name), value, err_msg=name)
