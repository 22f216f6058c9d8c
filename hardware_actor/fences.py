"""Geofences from the task's goal geometry: the string's reach, goal 2's cylinder, goal 3's cone.

Each fence is the goal's own boundary widened by ``slack_m``, so the goal's termination (or penalty) acts
first and the fence is the independent backstop; ``SafetyLimits.fence_margin_m`` then trims it inward.
"""

from __future__ import annotations

import math

from envs.mav.config import MavConfig
from envs.mav.goals import CylinderClimbGoal, FreeFlightGoal, GoalConfig
from hardware_actor.safety import Cone, Cylinder, Fence, Hemisphere

FENCE_SLACK_M = 0.15


def hanging_reach(cfg: MavConfig) -> float:
    """The largest CoM-to-anchor distance hanging still on the string: the longest string, the highest
    attachment point and the static stretch of the heaviest MAV on the softest string (randomisation
    spans included)."""
    s, rnd = cfg.string, cfg.randomisation
    length, attach = s.length_m, s.attach_height_m
    mass, stiffness = cfg.airframe.mass_kg, s.stiffness_n_per_m
    if rnd.enabled:
        length += rnd.string_length_offset_m[1]
        attach += rnd.attach_height_offset_m[1]
        mass *= rnd.mass_scale[1]
        stiffness = min(stiffness, rnd.string_stiffness_n_per_m[0])
    return length + attach + mass * cfg.gravity_m_s2 / stiffness


def task_fences(cfg: MavConfig, goal: GoalConfig, slack_m: float = FENCE_SLACK_M) -> tuple[Fence, ...]:
    """The fences for ``goal`` in the room of ``cfg``: always the string's reach (a hemisphere about the
    anchor), plus goal 2's cylinder or goal 3's (and the waypoint's) cone, each widened by ``slack_m``."""
    anchor = cfg.room.anchor_m
    fences: list[Fence] = [Hemisphere(anchor, hanging_reach(cfg) + slack_m)]
    if isinstance(goal, CylinderClimbGoal):
        lo, hi = cfg.room.box_min_m[2] - slack_m, cfg.room.box_max_m[2] + slack_m
        fences.append(Cylinder(anchor[:2], goal.radius_m + slack_m, lo, hi))
    elif isinstance(goal, FreeFlightGoal):
        half = math.radians(goal.cone_half_angle_deg)
        apex = (anchor[0], anchor[1], anchor[2] + slack_m / math.tan(half))  # slack_m wider at any depth
        fences.append(Cone(apex, half))
    return tuple(fences)
