"""The task geofences on their own: the string's reach and each goal's fence, checked against hand sums."""

from __future__ import annotations

import math

import pytest

from envs.mav.config import MavConfig
from envs.mav.goals import CylinderClimbGoal, FreeFlightGoal, StringClimbGoal, WaypointGoal
from hardware_actor.fences import hanging_reach, task_fences
from hardware_actor.safety import Cone, Cylinder, Hemisphere

STRING = {"length_m": 2.0, "attach_height_m": 0.05, "stiffness_n_per_m": 300.0}
SPANS = {
    "string_length_offset_m": (-0.02, 0.03),
    "attach_height_offset_m": (-0.01, 0.02),
    "mass_scale": (0.9, 1.2),
    "string_stiffness_n_per_m": (150.0, 400.0),
}
ROOM = {"anchor_m": (0.5, -0.25, 3.0), "box_min_m": (-3.0, -3.0, 0.1), "box_max_m": (3.0, 3.0, 3.2)}
MASS = 0.02985  # the default airframe, kg
FIXED = MavConfig(string=STRING, randomisation={"enabled": False}, gravity_m_s2=10.0, room=ROOM)
FIXED_REACH = 2.0 + 0.05 + MASS * 10.0 / 300.0


def test_the_reach_of_a_fixed_mav_is_string_attachment_and_stretch() -> None:
    assert hanging_reach(FIXED) == pytest.approx(FIXED_REACH)


@pytest.mark.parametrize(
    ("stiffness", "softest"), [(300.0, 150.0), (100.0, 100.0)]
)  # the softest of the config's and the span's
def test_the_randomised_reach_takes_each_span_at_its_worst(stiffness: float, softest: float) -> None:
    cfg = MavConfig(string=STRING | {"stiffness_n_per_m": stiffness}, randomisation=SPANS, gravity_m_s2=10.0)
    assert hanging_reach(cfg) == pytest.approx(2.03 + 0.07 + MASS * 1.2 * 10.0 / softest)


def test_the_string_climb_has_only_the_reach() -> None:
    assert task_fences(FIXED, StringClimbGoal(), slack_m=0.1) == (
        Hemisphere((0.5, -0.25, 3.0), pytest.approx(FIXED_REACH + 0.1)),
    )
    (default,) = task_fences(FIXED, StringClimbGoal())
    assert default.radius == pytest.approx(FIXED_REACH + 0.15)


def test_the_cylinder_climb_adds_its_cylinder_widened_by_the_slack() -> None:
    reach, cylinder = task_fences(FIXED, CylinderClimbGoal(radius_m=0.4), slack_m=0.1)
    assert isinstance(reach, Hemisphere)
    assert cylinder == Cylinder((0.5, -0.25), pytest.approx(0.5), pytest.approx(0.0), pytest.approx(3.3))


@pytest.mark.parametrize(
    "goal", [FreeFlightGoal(cone_half_angle_deg=30.0), WaypointGoal(cone_half_angle_deg=30.0)]
)
def test_free_flight_adds_a_cone_the_slack_wide_at_the_anchor(goal: FreeFlightGoal) -> None:
    reach, cone = task_fences(FIXED, goal, slack_m=0.1)
    assert isinstance(reach, Hemisphere) and isinstance(cone, Cone)
    assert cone.apex == pytest.approx((0.5, -0.25, 3.0 + 0.1 * math.sqrt(3.0)))  # tan 30 deg = 1/sqrt 3
    assert cone.half_angle == pytest.approx(math.pi / 6)
