"""The sim's PPM cast: its config, its agreement with the rig's safety layer, and the PPM frame wait."""

from __future__ import annotations

import numpy as np
import pytest

from envs.mav.config import MIXED_MIXING, ActionConfig, MavConfig
from envs.mav.goals import StringClimbGoal
from envs.mav.ppm import PpmCast
from envs.mav.sim import MavSim
from envs.mav.tasks import hanging_start
from hardware_actor.safety import SafetyLayer, SafetyLimits, command_dt


def test_the_configs_default_envelope_is_the_rigs() -> None:
    assert ActionConfig().rig_envelope() == SafetyLimits().envelope
    assert ActionConfig(mixing=MIXED_MIXING).rig_envelope().motor_channels == (0, 1)


@pytest.mark.parametrize(("hz", "step"), [(5.0, 200.0), (10.0, 100.0), (20.0, 50.0), (50.0, 20.0)])
def test_the_step_of_an_action_of_one_follows_the_rate(hz: float, step: float) -> None:
    assert MavConfig(control_hz=hz).ppm_step_us == pytest.approx(step)
    legacy = MavConfig(control_hz=hz, action={"envelope": "per_step"})
    assert legacy.ppm_step_us == 200.0  # the older cast: 200 us per step at any rate


def test_the_per_step_cast_is_the_older_one() -> None:
    cast = PpmCast(ActionConfig(envelope="per_step"), control_hz=50.0)
    ppm = np.array([[1500.0, 1500.0, 1500.0, 1500.0]])
    out = cast.step(ppm, np.array([[200.0, 0, 0, 0]]), np.array([[-1.0, 0.25, 1.0, 0.0]]))
    np.testing.assert_allclose(out, [[1300.0, 1550.0, 1700.0, 1500.0]])  # no rate, no hold, no rounding


def test_a_fractional_trim_is_refused_in_the_rig_envelope() -> None:
    with pytest.raises(ValueError, match="whole"):
        ActionConfig(trim_us=(1690.5, 1690.0, 1500.0, 1500.0))
    ActionConfig(envelope="per_step", trim_us=(1690.5, 1690.0, 1500.0, 1500.0))


@pytest.mark.parametrize("hz", [5.0, 10.0, 20.0, 50.0])
def test_the_sim_and_the_rigs_safety_layer_give_the_same_ppm_for_the_same_actions(hz: float) -> None:
    """The sim's cast and the rig's path (``PpmCast.target`` then ``SafetyLayer.filter``, as ``RigEnv.step``
    composes them) agree exactly at every control rate."""
    cfg = MavConfig(control_hz=hz, randomisation={"enabled": False})
    rng = np.random.default_rng(3)
    actions = np.clip(rng.normal(0.0, 0.8, (120, 4)), -1.0, 1.0)
    actions[::7] = np.sign(actions[::7])  # saturated steps, and reversals, often
    sim = MavSim(1, cfg)
    sim.reset(np.ones(1, bool), rng, hanging_start(sim, StringClimbGoal(), 1, rng))
    layer = SafetyLayer(SafetyLimits())
    cast, period = sim.cast, 1.0 / hz
    for _ in range(60):  # RigEnv.reset: ramp from idle to trim, then hold it one period (no motion history)
        held = layer.ppm == tuple(cast.trim)
        layer.filter(cast.trim, _level(), 0.0, period)
        if held:
            break
    assert layer.ppm == tuple(sim.ppm[0])
    sim_ppm, rig_ppm = [], []
    for a in actions:
        sim.step(a[None])
        target = cast.target(np.asarray(layer.ppm, float)[None], a[None])[0]
        verdict = layer.filter(target, _level(), 0.0, command_dt(period, period, layer.limits))
        sim_ppm.append(sim.ppm[0].copy())
        rig_ppm.append(np.asarray(verdict.ppm, float))
    np.testing.assert_array_equal(np.array(sim_ppm), np.array(rig_ppm))
    assert np.abs(np.diff(np.array(sim_ppm), axis=0)).max() == pytest.approx(cfg.ppm_step_us, abs=1.0)


def _level() -> np.ndarray:
    s = np.zeros(19)
    s[2], s[6] = 0.5, 1.0
    return s


def test_each_command_waits_for_its_ppm_frame_and_the_phase_walks_against_the_control_clock() -> None:
    cfg = MavConfig()  # 5 Hz: 200 ms mod 22.5 ms = 20 ms, so the wait shrinks by 2.5 ms a step (mod 22.5)
    sim, rng = MavSim(64, cfg), np.random.default_rng(5)
    sim.reset(np.ones(64, bool), rng, hanging_start(sim, StringClimbGoal(), 64, rng))
    base = sim.params.action_latency * cfg.substep_s
    waits = []
    for _ in range(30):
        waits.append(sim.action_latency_s() - base)
        sim.step(np.zeros((64, 4)))
    waits = np.array(waits)
    assert waits.min() >= 0.0 and waits.max() <= 0.0225 + 1e-9
    assert np.ptp(waits[0]) > 0.015  # the phase is drawn per env
    step = (waits[1:] - waits[:-1] + 0.01125) % 0.0225 - 0.01125  # wrapped change per step
    assert abs(np.median(step) + 0.0025) < 0.001 and np.abs(step + 0.0025).max() <= 0.002 + 0.001  # jitter


def test_no_ppm_frame_means_no_wait_and_the_older_timing() -> None:
    cfg = MavConfig(action={"ppm_frame_s": 0.0})
    sim, rng = MavSim(8, cfg), np.random.default_rng(5)
    sim.reset(np.ones(8, bool), rng, hanging_start(sim, StringClimbGoal(), 8, rng))
    for _ in range(5):
        np.testing.assert_allclose(sim.action_latency_s(), sim.params.action_latency * cfg.substep_s)
        sim.step(np.zeros((8, 4)))
    assert (
        MavConfig().max_action_latency_steps == 0 and MavConfig(control_hz=50.0).max_action_latency_steps == 3
    )
