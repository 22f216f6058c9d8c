"""The safety layer: table-driven rules and a property test that no action sequence breaks the limits."""

from __future__ import annotations

import logging
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from envs.mav.envelope import ActionEnvelope
from hardware_actor.safety import (
    Cone,
    Cylinder,
    Hemisphere,
    SafetyLayer,
    SafetyLimits,
    command_dt,
    state_fault,
    tilt_rad,
)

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


@pytest.mark.parametrize("fault", ["estop", "link_failsafe", "telemetry_lost"])
def test_an_outside_fault_wins_over_everything(fault: str) -> None:
    verdict = SafetyLayer(LIMITS).filter(np.full(4, 1500.0), hanging(), 0.0, DT, fault=fault)
    assert verdict.reason == fault and verdict.ppm == LIMITS.neutral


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


def test_neutral_must_lie_inside_the_envelope() -> None:
    with pytest.raises(ValueError, match="neutral"):
        SafetyLimits(neutral=(1000, 1100, 1500, 1500))


finite = st.floats(-1e4, 1e4)
steps = st.tuples(
    st.lists(st.one_of(finite, st.just(float("nan"))), min_size=4, max_size=4),
    st.floats(0.0, 0.5),  # dt
    st.sampled_from([0.0, 0.0, 0.0, 0.2]),  # mocap age: sometimes stale
    st.booleans(),  # reset after this step
)


@settings(max_examples=300, deadline=None)
@given(st.lists(steps, min_size=1, max_size=60), st.floats(50, 200))
def test_no_action_sequence_violates_the_limits(seq: list, step: float) -> None:
    limits = SafetyLimits(ActionEnvelope(max_step_us=step, max_rate_us_per_s=800.0))
    layer = SafetyLayer(limits)
    prev, prev_delta, tripped = np.asarray(limits.neutral, float), np.zeros(4), False
    for target, dt, age, reset in seq:
        verdict = layer.filter(np.asarray(target), hanging(), age, dt)
        ppm = np.asarray(verdict.ppm, float)
        assert np.all((ppm >= 1100) & (ppm <= 1900)) and np.all(ppm == np.rint(ppm))
        if not verdict.ok or tripped:  # a trip cuts to idle and holds it until reset
            assert verdict.ppm == limits.neutral and not verdict.ok
            prev_delta, tripped = np.zeros(4), True
        else:
            delta = ppm - prev
            assert np.all(np.abs(delta) <= min(step, 800.0 * dt) + 1e-9)
            assert np.all(delta[:2] * prev_delta[:2] >= 0.0)  # no motor reverses without a hold
            prev_delta = delta
        prev = ppm
        if reset:
            layer.reset()
            prev, prev_delta, tripped = np.asarray(limits.neutral, float), np.zeros(4), False


@pytest.mark.parametrize(
    ("quat", "reason"),
    [
        ((0.0, 0.0, 0.0, 0.0), "bad_quaternion"),  # a zero quaternion reads tilt 0 but is no attitude
        ((0.0, 0.0, 0.0, 1.06), "bad_quaternion"),
        ((0.0, 0.0, 0.0, 0.94), "bad_quaternion"),
        ((1e200, 1e200, 0.0, 0.0), "bad_quaternion"),  # finite values whose norm overflows
        ((0.0, 0.0, 0.0, 1.04), None),  # within the tolerance
        ((0.0, 0.0, 0.0, -1.0), None),  # -q is the same attitude
    ],
)
def test_a_quaternion_that_is_not_a_unit_one_trips(quat: tuple[float, ...], reason: str | None) -> None:
    assert state_fault(hanging(quat=quat), 0.0, LIMITS) == reason


def test_a_nan_in_any_comparison_trips() -> None:
    for fence in (
        Hemisphere((0.0, 0.0, 3.0), 2.9),
        Cylinder((0.0, 0.0), 1.0, 0.2, 2.5),
        Cone((0.0, 0.0, 3.0), 0.3),
    ):
        assert fence.violated(np.array([np.nan, 0.0, 1.0]), 0.05)
        assert fence.violated(np.array([0.0, 0.0, np.nan]), 0.05)
    assert state_fault(hanging(), float("nan"), LIMITS) == "nan_state"
    assert state_fault(hanging()[:18], 0.0, LIMITS) == "nan_state"  # a short state is no state


@pytest.mark.parametrize(
    ("fence", "inside", "outside"),
    [
        # off-centre axes and anchors, both sides of each boundary (0.05 m margin)
        (Cylinder((1.0, -2.0), 0.5, 0.2, 2.5), [(1.44, -2.0, 1.0), (1.0, -1.56, 1.0), (1.0, -2.0, 0.26)],
         [(1.46, -2.0, 1.0), (0.54, -2.0, 1.0), (1.0, -2.46, 1.0), (1.0, -2.0, 0.24), (1.0, -2.0, 2.46)]),
        (Cone((1.0, -1.0, 3.0), math.radians(45)), [(1.0, -1.0, 2.9), (1.94, -1.0, 2.0), (1.0, -0.06, 2.0)],
         [(1.0, -1.0, 3.0), (1.96, -1.0, 2.0), (0.04, -1.0, 2.0), (1.0, -1.96, 2.0)]),
        (Hemisphere((1.0, 1.0, 3.0), 2.0), [(1.0, 1.0, 1.06), (2.94, 1.0, 3.0), (1.0, -0.94, 3.0)],
         [(1.0, 1.0, 1.04), (-0.96, 1.0, 3.0), (1.0, 2.96, 3.0)]),
    ],
)  # fmt: skip
def test_fences_off_the_origin(fence, inside: list, outside: list) -> None:
    for pos in inside:
        assert not fence.violated(np.asarray(pos), 0.05), pos
    for pos in outside:
        assert fence.violated(np.asarray(pos), 0.05), pos


def test_the_boundary_itself_is_outside() -> None:
    """Exactly ``radius - margin`` away is a breach (``>=``), a hair inside is not."""
    h = Hemisphere((0.0, 0.0, 0.0), 1.0)
    assert h.violated(np.array([0.95, 0.0, 0.0]), 0.05) and not h.violated(np.array([0.9499, 0.0, 0.0]), 0.05)
    c = Cylinder((0.0, 0.0), 1.0, 0.0, 2.0)
    assert c.violated(np.array([0.95, 0.0, 1.0]), 0.05) and not c.violated(np.array([0.9499, 0.0, 1.0]), 0.05)
    assert not c.violated(np.array([0.0, 0.0, 0.05]), 0.05) and c.violated(np.array([0.0, 0.0, 0.0499]), 0.05)
    assert not c.violated(np.array([0.0, 0.0, 1.95]), 0.05) and c.violated(np.array([0.0, 0.0, 1.9501]), 0.05)
    k = Cone((0.0, 0.0, 1.0), math.radians(45))
    assert k.violated(np.array([0.95, 0.0, 0.0]), 0.05) and not k.violated(np.array([0.9499, 0.0, 0.0]), 0.05)


def test_every_trip_is_counted_once_per_trip_and_the_idle_pose_is_whole_microseconds() -> None:
    layer = SafetyLayer(LIMITS)
    for _ in range(3):
        layer.filter(np.full(4, 1500.0), hanging(), 0.2, DT)  # stale: trips
        layer.filter(np.full(4, 1500.0), hanging(), 0.0, DT)  # latched: no new count
        layer.reset()
    assert layer.interventions["trip:stale_mocap"] == 3
    verdict = layer.trip("estop")
    assert verdict.ppm == LIMITS.neutral and all(type(v) is int for v in verdict.ppm)


def test_the_envelope_dt_forgives_a_little_jitter_and_nothing_more() -> None:
    assert command_dt(0.197, 0.2, LIMITS) == 0.2  # 3 ms early: on time
    assert command_dt(0.23, 0.2, LIMITS) == 0.23  # late: the time it really was
    assert command_dt(0.19, 0.2, LIMITS) == 0.19  # 10 ms early (a catch-up after a stall): its own time
    layer = SafetyLayer(LIMITS)
    verdict = layer.filter(
        np.array([1900.0, 1100, 1500, 1500]), hanging(), 0.0, command_dt(0.05, 0.2, LIMITS)
    )
    assert verdict.ppm[0] == 1150  # 50 ms after the last command: 50 us at 1000 us/s


def test_motor_channels_follow_the_envelope_and_servos_may_reverse() -> None:
    layer = SafetyLayer(SafetyLimits(ActionEnvelope(motor_channels=(0,))))
    up, down = np.array([1300.0, 1300, 1700, 1700]), np.array([1100.0, 1100, 1300, 1300])
    layer.filter(up, hanging(), 0.0, DT)
    verdict = layer.filter(down, hanging(), 0.0, DT)
    assert verdict.ppm == (1300, 1100, 1500, 1500)  # channel 0 holds; channel 1 (not a motor) and servos go


@pytest.mark.parametrize("half_angle_deg", [30.0, 45.0, 60.0])
def test_a_point_exactly_on_an_off_centre_cone_is_a_breach(half_angle_deg: float) -> None:
    """``r == depth * tan(half_angle) - margin`` to the last bit is outside (the code's ``<``), one ulp
    inward is inside; the apex is off the origin (in y and z) so a swapped coordinate shows."""
    cone, margin = Cone((0.0, -0.25, 1.5), math.radians(half_angle_deg)), 0.05
    edge = 1.0 * math.tan(cone.half_angle) - margin  # 1 m below the apex: depth 1.5 - 0.5, exactly
    assert cone.violated(np.array([edge, -0.25, 0.5]), margin)
    assert not cone.violated(np.array([np.nextafter(edge, 0.0), -0.25, 0.5]), margin)
    assert cone.violated(np.array([0.0, -0.25, 1.5]), 0.0)  # the apex itself: no depth, no room
    assert cone.violated(np.array([0.05, -0.25, 1.5]), -0.1)  # level with the apex is not below it, even
    # with a slack (negative) margin that would let r < depth * tan - margin hold there


def test_each_limit_is_inclusive_at_its_own_value() -> None:
    """The neutral pose may sit on the range's edge; a command exactly ``jitter_s`` early is on time; mocap
    exactly ``stale_s`` old, a quaternion norm exactly ``quat_norm_tol`` off and a tilt of exactly
    ``tilt_max_rad`` are still flyable."""
    assert SafetyLimits(neutral=(1900, 1100, 1100, 1900)).neutral == (1900, 1100, 1100, 1900)
    assert command_dt(0.2 - LIMITS.jitter_s, 0.2, LIMITS) == 0.2
    assert state_fault(hanging(), LIMITS.stale_s, LIMITS) is None
    loose = SafetyLimits(quat_norm_tol=0.5, tilt_max_rad=None)
    assert state_fault(hanging(quat=(0.0, 0.0, 0.0, 1.5)), 0.0, loose) is None  # |1.5 - 1| == 0.5
    q = (math.sin(0.3), 0.0, 0.0, math.cos(0.3))
    at = SafetyLimits(tilt_max_rad=tilt_rad(np.asarray(q)))
    assert state_fault(hanging(quat=q), 0.0, at) is None
    below = SafetyLimits(tilt_max_rad=float(np.nextafter(at.tilt_max_rad, 0.0)))
    assert state_fault(hanging(quat=q), 0.0, below) == "tilt"


def test_the_quaternion_checks_read_only_the_quaternion() -> None:
    state = hanging()
    state[7:] = 0.9  # velocities and the rest: no part of the attitude
    assert state_fault(state, 0.0, LIMITS) is None
    state[3:7] = (math.sin(0.75), 0.0, 0.0, math.cos(0.75))  # 86 degrees of roll, however fast it moves
    assert state_fault(state, 0.0, LIMITS) == "tilt"


def test_an_overflowing_norm_trips_without_a_warning() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert state_fault(hanging(quat=(1e200, 1e200, 0.0, 0.0)), 0.0, LIMITS) == "bad_quaternion"


def test_a_trip_is_logged_once_with_its_reason(caplog: pytest.LogCaptureFixture) -> None:
    layer = SafetyLayer(LIMITS)
    with caplog.at_level(logging.WARNING, logger="hardware_actor.safety"):
        for _ in range(3):
            layer.filter(np.full(4, 1500.0), hanging(), 0.2, DT)  # stale, then latched
    assert [r.getMessage() for r in caplog.records] == ["safety trip: stale_mocap -> idle"]
