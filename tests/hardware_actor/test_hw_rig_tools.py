"""Issue 5's rig tools: task geofences, the e-stop (stop file, Ctrl-C), emulator knobs, demonstrations."""

from __future__ import annotations

import os
import re
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from deploy.cli import main
from envs.mav.config import MavConfig
from envs.mav.sim import MavSim
from envs.mav.tasks import GOALS, hanging_start
from hardware_actor.demo import load_demos
from hardware_actor.emulator.rig import EmulatorConfig, RigEmulator
from hardware_actor.emulator.service import EmulatorProcess
from hardware_actor.estop import EStop, clear_stop, request_stop
from hardware_actor.fences import FENCE_SLACK_M, hanging_reach, task_fences
from hardware_actor.mocap.udp_source import UdpMocapSource
from hardware_actor.rig_env import RigEnv
from hardware_actor.safety import SafetyLimits, state_fault
from hardware_actor.serial_link import SerialLink
from hardware_actor.spool import TransitionSpool

IDLE = (1100, 1100, 1500, 1500)
CFG = MavConfig()


def state_at(dx: float, dy: float, dz: float) -> np.ndarray:
    """A level, still 19-value mocap state at ``(dx, dy, dz)`` from the anchor."""
    s = np.zeros(19)
    s[:3], s[6] = np.asarray(CFG.room.anchor_m) + np.array([dx, dy, dz]), 1.0
    return s


@pytest.mark.parametrize("goal_name", sorted(GOALS))
def test_task_fences_allow_hanging_at_full_string_length_and_trip_beyond(goal_name: str) -> None:
    limits = SafetyLimits(fences=task_fences(CFG, GOALS[goal_name].config()))
    rng = np.random.default_rng(0)
    for _ in range(50):  # hanging at the longest randomised reach, swung up to 0.15 m off the vertical
        off = rng.uniform(-0.15, 0.15, 2)
        depth = np.sqrt(hanging_reach(CFG) ** 2 - off @ off)
        assert state_fault(state_at(*off, -depth), 0.0, limits) is None
    beyond = state_at(0.0, 0.0, -(hanging_reach(CFG) + FENCE_SLACK_M))
    assert state_fault(beyond, 0.0, limits) == "geofence"


def test_randomised_sims_hanging_at_idle_and_trim_never_touch_the_fence() -> None:
    cfg, goal = MavConfig(), GOALS["string_climb"].config()
    limits = SafetyLimits(fences=task_fences(cfg, goal), tilt_max_rad=None)  # the fence alone
    rng = np.random.default_rng(1)
    sim = MavSim(64, cfg)  # 64 randomised MAVs (string length, stiffness, mass, attachment)
    sim.reset(np.ones(64, bool), rng, hanging_start(sim, goal, 64, rng))
    for ppm in [IDLE] * 5 + [tuple(sim.cast.trim)] * 5:
        sim.ppm[:] = ppm
        sim.step(np.zeros((64, 4)))
        assert all(state_fault(s[:19], 0.0, limits) is None for s in sim.observe_raw())


def test_goal_geometry_fences_trip_outside_cylinder_and_cone() -> None:
    cyl = GOALS["cylinder_climb"].config()
    out_cyl = state_at(cyl.radius_m + FENCE_SLACK_M, 0.0, -1.0)
    assert state_fault(out_cyl, 0.0, SafetyLimits(fences=task_fences(CFG, cyl))) == "geofence"
    free = GOALS["free_flight"].config()
    wide = 2.0 * np.tan(np.radians(free.cone_half_angle_deg)) + FENCE_SLACK_M
    out_cone = state_at(wide, 0.0, -2.0)
    assert state_fault(out_cone, 0.0, SafetyLimits(fences=task_fences(CFG, free))) == "geofence"
    string = SafetyLimits(fences=task_fences(CFG, GOALS["string_climb"].config()))
    assert state_fault(out_cone, 0.0, string) is None  # goal 1 has only the string's reach


def test_rig_env_fences_default_to_the_task_and_can_be_overridden(emulated) -> None:
    _, link, mocap = emulated
    env = RigEnv("tether/MAV-CylinderClimb-v0", link, mocap)
    assert env.safety.limits.fences == task_fences(env.cfg, env.goal) and len(env.safety.limits.fences) == 2
    assert RigEnv("tether/MAV-CylinderClimb-v0", link, mocap, fences=()).safety.limits.fences == ()


def test_stop_file_puts_the_ppm_at_failsafe_and_truncates_the_episode(
    emulated, tmp_path: Path, wait_until
) -> None:
    """The outcome on the emulator; that the idle reaches the PPM within a keepalive period of rig time
    (well inside a control period) is test_hw_link_guard.py's."""
    emu, link, mocap = emulated
    stop_file = tmp_path / "STOP"
    env = RigEnv(
        "tether/MAV-StringClimb-v0", link, mocap, confirm=lambda: True, estop=EStop(stop_file),
        max_episode_steps=50, limits=SafetyLimits(stale_s=0.5),  # a starved emulator must not trip it first
    )  # fmt: skip
    _, info = env.reset()  # the task's fences hold the emulated MAV hanging on its (randomised) string
    assert info["safety"] is None
    results: list[tuple[bool, bool, dict]] = []

    def fly() -> None:
        terminated, truncated, info = False, False, {}
        for _ in range(50):
            _, _, terminated, truncated, info = env.step(np.zeros(4))
            if terminated or truncated:
                break
        results.append((terminated, truncated, info))

    flyer = threading.Thread(target=fly)
    flyer.start()
    sent = len(emu.arduino.accepted)
    wait_until(lambda: len(emu.arduino.accepted) > sent + 1, timeout=1.0)  # just after a step's send:
    assert emu.arduino.channels()[0] != IDLE  # the worst moment, a whole period before the next check
    request_stop(stop_file)
    wait_until(lambda: emu.arduino.channels()[0] == IDLE, timeout=2.0)
    flyer.join(timeout=5.0)
    assert results == [(False, True, results[0][2])] and results[0][2]["safety"] == "estop"  # a truncation
    assert env.safety.interventions["trip:estop"] == 1
    assert clear_stop(stop_file) and not env.estop()


def test_first_ctrl_c_raises_the_estop_and_a_second_interrupts(tmp_path: Path, wait_until) -> None:
    estop = EStop(tmp_path / "STOP")
    before = signal.getsignal(signal.SIGINT)  # default, or SIG_IGN under nohup / a background job
    with estop.on_sigint():
        assert not estop()
        os.kill(os.getpid(), signal.SIGINT)
        wait_until(estop, timeout=1.0)
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
            wait_until(lambda: False, timeout=1.0)
    assert signal.getsignal(signal.SIGINT) is before  # the previous handler is back


def test_cli_stop_writes_and_clears_the_stop_file(tmp_path: Path, capsys) -> None:
    stop_file = tmp_path / "run" / "STOP"
    assert main(["rig", "stop", "--stop-file", str(stop_file)]) == 0 and EStop(stop_file)()
    assert main(["rig", "stop", "--stop-file", str(stop_file), "--clear"]) == 0 and not stop_file.exists()
    assert str(stop_file) in capsys.readouterr().out


def test_emulator_delay_and_frozen_stream(firmware_lib: Path, wait_until) -> None:
    with (
        UdpMocapSource() as mocap,
        RigEmulator(EmulatorConfig(mocap.address, mocap_delay_s=0.05), firmware_lib) as emu,
    ):
        ages = []
        for _ in range(20):
            got = mocap.wait_for((mocap.latest().frame.seq + 1) if mocap.latest() else 0, timeout=1.0)
            ages.append(time.time() - got.frame.stamp)
        assert float(np.median(ages)) >= 0.045  # held 50 ms after capture (how long beyond: a figure)
        emu.freeze_mocap.set()
        first = mocap.wait_for(mocap.latest().frame.seq + 8, timeout=1.0)  # past the 5 in flight
        later = mocap.wait_for(first.frame.seq + 5, timeout=1.0)
        assert later.frame.values == first.frame.values and later.frame.stamp > first.frame.stamp
        emu.freeze_mocap.clear()
        wait_until(lambda: mocap.latest().frame.values != first.frame.values, timeout=1.0)


def test_auto_reset_on_the_emulator_is_refused_before_anything_opens(tmp_path: Path) -> None:
    argv = ["rig", "record", "--emulate", "--auto-reset", "--out", str(tmp_path / "demos")]
    with pytest.raises(SystemExit, match="emulated MAV keeps swinging"):
        main(argv)
    assert not (tmp_path / "demos").exists()  # nothing written


def test_record_scripted_demos_on_the_emulator_and_load_them(
    firmware_lib: Path, tmp_path: Path, capsys
) -> None:
    out = tmp_path / "demos"
    argv = ["rig", "record", "--emulate", "--firmware-lib", str(firmware_lib), "--out", str(out)]
    argv += ["--episodes", "2", "--max-steps", "3", "--stop-file", str(tmp_path / "STOP")]
    argv += ["--time-scale", "3"]  # emulator and actor on one clock, 3 x real time
    assert main(argv) == 0
    batches = list(load_demos(out))
    recorded = re.search(r"recorded 2 episodes, (\d+) demo transitions", capsys.readouterr().out)
    assert recorded and 2 <= int(recorded[1]) <= 6  # an episode may end early on a safety trip
    assert {b.source for b in batches} == {"demo"} and sum(len(b) for b in batches) == int(recorded[1])
    for b in batches:
        assert all(np.isfinite(a).all() for a in b.arrays().values() if a.dtype.kind == "f")
    real = TransitionSpool(tmp_path / "real", "rig0")
    real.append(batches[0].__class__(**{**batches[0].__dict__, "source": "real"}))
    real.close()
    with pytest.raises(ValueError, match="source 'real'"):
        list(load_demos(tmp_path / "real"))


def test_cli_emulate_announces_attachable_endpoints_and_runs_its_fault_schedule(firmware_lib: Path) -> None:
    with UdpMocapSource() as mocap:
        args = (
            "--mocap-port",
            str(mocap.address[1]),
            "--firmware-lib",
            str(firmware_lib),
            "--fault",
            "cut@1",
        )
        with EmulatorProcess(*args) as emu:
            assert emu.wait_line("mocap: ", 5.0) == f"mocap: udp 127.0.0.1:{mocap.address[1]}"
            assert mocap.wait_for(5, timeout=5.0) is not None  # the stream reaches the actor's port
            link = SerialLink(emu.serial)
            assert link.rearm()
            ack = link.wait_ack(link.command((1500,) * 4), timeout_s=1.0)
            assert ack is not None and ack.ppm == (1500,) * 4  # the firmware core answers over the pty
            emu.wait_line("fault: cut on", 5.0)
            assert not link.rearm(timeout_s=0.5)  # the cable is cut: nothing answers
            assert link.fault == "telemetry_lost"
            link.close()
        assert emu.returncode == 0  # Ctrl-C ends it cleanly
