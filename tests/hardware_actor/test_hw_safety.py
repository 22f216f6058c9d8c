"""The safety layer: table-driven rules and a property test that no action sequence breaks the limits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hardware_actor.safety import Cone, Cylinder, Hemisphere, SafetyLayer, SafetyLimits, state_fault

DT = 0.2
LIMITS = SafetyLimits(fences=(Hemisphere((0.0, 0.0, 3.0), 2.9),))


def hanging(x: float = 0.0, z: float = 0.5, quat: tuple[float, ...] = (0, 0, 0, 1)) -> np.ndarray:
    """A 19-value mocap state at (x, 0, z) with the given attitude and no motion."""
    s = np.zeros(19)
    s[0], s[2] = x, z
    s[3:7] = quat
    return s


@pytest.mark.parametrize(
    ("target", "expected"),
    [
        ((1900, 1100, 1500, 1500), (1300, 1100, 1500, 1500)),  # +200 per step from idle
        ((1100, 1100, 1000, 2500), (1100, 1100, 1300, 1700)),  # servos slew too; range stays
        ((1150, 1100, 1550, 1450), (1150, 1100, 1550, 1450)),  # small moves pass through
    ],
)
def test_one_step_from_idle(target: tuple[int, ...], expected: tuple[int, ...]) -> None:
    layer = SafetyLayer(LIMITS)
    verdict = layer.filter(np.asarray(target, float), hanging(), age_s=0.01, dt=DT)
    assert verdict.ok and verdict.ppm == expected


def test_motor_cannot_reverse_without_a_hold() -> None:
    layer = SafetyLayer(LIMITS)
    up, down = np.array([1900.0, 1900, 1500, 1500]), np.array([1100.0, 1100, 1500, 1500])
    seq = [layer.filter(t, hanging(), 0.01, DT).ppm[0] for t in (up, up, down, down, down)]
    assert seq == [1300, 1500, 1500, 1300, 1100]  # +200, +200, hold (jerk limit), -200, -200
    assert layer.interventions["limited"] == 4  # the last step reaches its target


def test_per_second_cap_scales_the_step_with_dt() -> None:
    layer = SafetyLayer(LIMITS)
    assert layer.filter(np.array([1900.0, 1100, 1500, 1500]), hanging(), 0.01, dt=0.05).ppm[0] == 1150


@pytest.mark.parametrize(
    ("state", "age", "reason"),
    [
        (hanging(), 0.101, "stale_mocap"),
        (hanging(z=float("nan")), 0.0, "nan_state"),
        (hanging(x=2.5, z=1.5), 0.0, "geofence"),  # 2.9 m string, 5 cm margin
        (hanging(quat=(math.sin(0.75), 0, 0, math.cos(0.75))), 0.0, "tilt"),  # 86 deg roll
        (hanging(), float("inf"), "nan_state"),
    ],
)
def test_state_faults_trip_to_idle_and_latch(state: np.ndarray, age: float, reason: str) -> None:
    layer = SafetyLayer(LIMITS)
    layer.filter(np.array([1500.0, 1500, 1600, 1400]), hanging(), 0.0, DT)
    verdict = layer.filter(np.array([1500.0, 1500, 1600, 1400]), state, age, DT)
    assert (verdict.ok, verdict.ppm, verdict.reason) == (False, LIMITS.neutral, reason)
    later = layer.filter(np.array([1500.0, 1500, 1600, 1400]), hanging(), 0.0, DT)
    assert not later.ok and later.ppm == LIMITS.neutral and layer.interventions[f"trip:{reason}"] == 1
    layer.reset()
    assert layer.filter(np.array([1500.0, 1500, 1600, 1400]), hanging(), 0.0, DT).ok


@pytest.mark.parametrize("bad", [[float("nan"), 1500, 1500, 1500], [1500, float("-inf"), 1500, 1500], [1]])
def test_bad_policy_output_trips(bad: list[float]) -> None:
    verdict = SafetyLayer(LIMITS).filter(np.asarray(bad, float), hanging(), 0.0, DT)
    assert not verdict.ok and verdict.reason == "nan_action" and verdict.ppm == LIMITS.neutral


def test_estop_wins_over_everything() -> None:
    verdict = SafetyLayer(LIMITS).filter(np.full(4, 1500.0), hanging(), 0.0, DT, estop=True)
    assert verdict.reason == "estop" and verdict.ppm == LIMITS.neutral


@pytest.mark.parametrize(
    ("fence", "pos", "violated"),
    [
        (Cylinder((0.0, 0.0), 1.0, 0.2, 2.5), (0.5, 0.5, 1.0), False),
        (Cylinder((0.0, 0.0), 1.0, 0.2, 2.5), (0.7, 0.7, 1.0), True),
        (Cylinder((0.0, 0.0), 1.0, 0.2, 2.5), (0.0, 0.0, 0.1), True),
        (Cone((0.0, 0.0, 3.0), math.radians(20)), (0.3, 0.0, 1.0), False),
        (Cone((0.0, 0.0, 3.0), math.radians(20)), (0.8, 0.0, 1.0), True),
        (Cone((0.0, 0.0, 3.0), math.radians(20)), (0.0, 0.0, 3.1), True),
        (Hemisphere((0.0, 0.0, 3.0), 2.9), (0.0, 0.0, 0.2), False),
        (Hemisphere((0.0, 0.0, 3.0), 2.9), (0.0, 0.0, 0.12), True),  # taut string, inside the margin
    ],
)
def test_fences(fence: Cylinder | Cone | Hemisphere, pos: tuple[float, ...], violated: bool) -> None:
    state = hanging(x=pos[0], z=pos[2])
    state[1] = pos[1]
    assert (state_fault(state, 0.0, SafetyLimits(fences=(fence,))) == "geofence") is violated


def test_jerk_must_not_be_below_zeta() -> None:
    with pytest.raises(ValueError, match="motor_jerk_us"):
        SafetyLimits(zeta_us=200, motor_jerk_us=100)


finite = st.floats(-1e4, 1e4)
steps = st.tuples(
    st.lists(st.one_of(finite, st.just(float("nan"))), min_size=4, max_size=4),
    st.floats(0.0, 0.5),  # dt
    st.sampled_from([0.0, 0.0, 0.0, 0.2]),  # mocap age: sometimes stale
    st.booleans(),  # reset after this step
)


@settings(max_examples=300, deadline=None)
@given(st.lists(steps, min_size=1, max_size=60), st.floats(200, 400), st.floats(50, 200))
def test_no_action_sequence_violates_the_limits(seq: list, jerk: float, zeta: float) -> None:
    limits = SafetyLimits(zeta_us=zeta, motor_jerk_us=jerk, max_rate_us_per_s=800.0)
    layer = SafetyLayer(limits)
    prev, prev_delta, tripped = np.asarray(limits.neutral, float), np.zeros(4), False
    for target, dt, age, reset in seq:
        verdict = layer.filter(np.asarray(target), hanging(), age, dt)
        ppm = np.asarray(verdict.ppm, float)
        assert np.all((ppm >= 1100) & (ppm <= 1900))
        if not verdict.ok or tripped:  # a trip cuts to idle and holds it until reset
            assert verdict.ppm == limits.neutral and not verdict.ok
            prev_delta, tripped = np.zeros(4), True
        else:
            delta = ppm - prev
            assert np.all(np.abs(delta) <= min(zeta, 800.0 * dt) + 1e-9)
            assert np.all(np.abs(delta[:2] - prev_delta[:2]) <= jerk + 1e-9)
            prev_delta = delta
        prev = ppm
        if reset:
            layer.reset()
            prev, prev_delta, tripped = np.asarray(limits.neutral, float), np.zeros(4), False
