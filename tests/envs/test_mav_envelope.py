"""The action envelope, shared by the sim's PPM cast and the rig's safety layer."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from envs.mav.config import MIXED_MIXING, ActionConfig, MavConfig
from envs.mav.envelope import ActionEnvelope
from envs.mav.goals import StringClimbGoal
from envs.mav.ppm import PpmCast
from envs.mav.sim import MavSim
from envs.mav.tasks import hanging_start
from hardware_actor.safety import SafetyLayer, SafetyLimits, command_dt

ENVELOPE = ActionEnvelope()
IDLE = np.array([1100.0, 1100.0, 1500.0, 1500.0])


@pytest.mark.parametrize(
    ("dt", "step"), [(0.2, 200.0), (0.1, 100.0), (0.05, 50.0), (0.02, 20.0), (1.0, 200.0)]
)
def test_the_slew_is_a_rate_capped_per_command(dt: float, step: float) -> None:
    assert ENVELOPE.step_us(dt) == pytest.approx(step)


@pytest.mark.parametrize("dt", [0.0, -0.1])
def test_no_time_no_motion(dt: float) -> None:
    assert ENVELOPE.step_us(dt) == 0.0
    out = ENVELOPE.limit(IDLE, np.zeros(4), IDLE + 300.0, dt)
    np.testing.assert_array_equal(out, IDLE)


def test_range_and_slew_per_channel() -> None:
    prev = np.array([1150.0, 1850.0, 1500.0, 1500.0])
    out = ENVELOPE.limit(prev, np.zeros(4), np.array([900.0, 2500.0, 1700.0, 1370.0]), 0.1)
    np.testing.assert_array_equal(out, [1100.0, 1900.0, 1600.0, 1400.0])  # floor, ceiling, +100, -100


def test_a_motor_holds_one_command_before_it_reverses_a_servo_need_not() -> None:
    prev, rising = np.array([1500.0, 1500.0, 1500.0, 1500.0]), np.array([200.0, -200.0, 200.0, -200.0])
    out = ENVELOPE.limit(prev, rising, np.array([1300.0, 1700.0, 1300.0, 1700.0]), 0.2)
    np.testing.assert_array_equal(out, [1500.0, 1500.0, 1300.0, 1700.0])  # motors hold, servos reverse
    held = ENVELOPE.limit(out, out - prev, np.array([1300.0, 1700.0, 1300.0, 1700.0]), 0.2)
    np.testing.assert_array_equal(held, [1300.0, 1700.0, 1300.0, 1700.0])  # after the hold, they may


def test_the_motor_channels_are_configurable() -> None:
    env = ActionEnvelope(motor_channels=(2,))
    out = env.limit(np.full(4, 1500.0), np.full(4, 100.0), np.full(4, 1400.0), 0.2)
    np.testing.assert_array_equal(out, [1400.0, 1400.0, 1500.0, 1400.0])


def test_steps_are_whole_microseconds_truncated_toward_the_last_value() -> None:
    prev = np.array([1300.0, 1300.0, 1500.0, 1500.0])
    out = ENVELOPE.limit(prev, np.zeros(4), prev + np.array([10.9, -10.9, 0.4, -0.6]), 0.2)
    np.testing.assert_array_equal(out, prev + np.array([10.0, -10.0, 0.0, 0.0]))
    at_15_hz = ENVELOPE.limit(prev, np.zeros(4), prev + 500.0, 1.0 / 15.0)  # 66.67 us allowed
    np.testing.assert_array_equal(at_15_hz, prev + 66.0)


def test_it_works_on_batches() -> None:
    prev = np.tile(IDLE, (3, 1))
    delta = np.array([[0.0] * 4, [-1.0, 0, 0, 0], [5.0, 0, 0, 0]])
    out = ENVELOPE.limit(prev, delta, prev + 150.0, 0.2)
    assert out.shape == (3, 4)
    np.testing.assert_array_equal(out[:, 0], [1250.0, 1100.0, 1250.0])  # row 1 falling: holds first


@pytest.mark.parametrize(
    "bad",
    [
        {"ppm_min_us": 1900, "ppm_max_us": 1100},
        {"max_step_us": 0.0},
        {"max_rate_us_per_s": -1.0},
        {"motor_channels": (4,)},
    ],
)
def test_a_bad_envelope_is_refused(bad: dict) -> None:
    with pytest.raises(ValueError):
        ActionEnvelope(**bad)


targets = st.lists(st.lists(st.floats(-3000, 5000), min_size=4, max_size=4), min_size=1, max_size=40)


@settings(max_examples=200, deadline=None)
@given(targets, st.floats(0.0, 0.5))
def test_no_target_sequence_leaves_the_envelope(seq: list, dt: float) -> None:
    prev, delta = IDLE.copy(), np.zeros(4)
    for target in seq:
        new = ENVELOPE.limit(prev, delta, np.asarray(target), dt)
        step = new - prev
        assert np.all((new >= 1100) & (new <= 1900)) and np.all(new == np.rint(new))
        assert np.all(np.abs(step) <= ENVELOPE.step_us(dt))
        assert np.all(step[:2] * delta[:2] >= 0.0)  # a motor never reverses without a zero step between
        prev, delta = new, step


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
