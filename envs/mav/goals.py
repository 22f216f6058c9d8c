"""The goals' geometry, rewards and termination: pure functions of the raw 23-value observation.

Nothing here reads the true state, so the rig computes exactly the same reward and termination from
mocap and its own PPM. Every function takes ``obs`` (N, 23) raw, ``prev_ppm`` (N, 4) (the PPM before
this step's action), the rig's :class:`MavConfig` and the goal's config, and returns
``(terms, terminated)``: a dict of reward terms (their sum is the reward) and a bool array.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from pydantic import Field, PositiveFloat

from envs.mav import quat
from envs.mav.config import FrozenConfig, MavConfig, NonNeg, Vec3
from envs.mav.layout import OMEGA, POS, PPM, QUAT, VEL

Array = NDArray[np.float64]
Terms = dict[str, Array]
Mask = NDArray[np.bool_]


class GoalConfig(FrozenConfig):
    """Weights shared by every goal."""

    climb_weight: float = 1.0  # reward per m/s of upward velocity
    wear_weight: NonNeg = 0.05  # penalty per full step (MavConfig.ppm_step_us) of |dPPM|, channel mean
    crash_penalty: NonNeg = 10.0  # on a safety termination (floor, ceiling, walls, tumbling)
    max_rate_rad_s: PositiveFloat = 40.0  # observed angular speed above this is an unsafe state
    # observed tilt (body z from world z) above this is unsafe; None: no limit. For training that will fly
    # the rig, set the rig's safety tilt (SafetyLimits.tilt_max_rad, 80 deg), where the rig ends an episode
    max_tilt_deg: float | None = Field(default=None, gt=0.0, le=180.0)


class StringClimbGoal(GoalConfig):
    """Goal 1: climb from hanging at rest; the string may carry the MAV. The reward is the height held
    (the reference's "the reward rewards height z"), so a crash forfeits every later step's height; a
    reward on upward velocity instead sums to the net climb, which a climb into the ceiling collects
    before its crash penalty."""

    swing_m: NonNeg = 0.1  # initial horizontal offset, uniform in +-swing_m per axis
    height_weight: NonNeg = 1.0  # reward per metre above the hanging height, per step
    climb_weight: float = 0.0


class CylinderClimbGoal(StringClimbGoal):
    """Goal 2: height counts only above ``gate_z_m`` (default: where the cylinder meets the string's
    sphere), from the gate up and inside the vertical cylinder of ``radius_m`` about the anchor; outside
    it above the gate is penalised."""

    radius_m: PositiveFloat = 0.5
    gate_z_m: float | None = None
    outside_weight: NonNeg = 2.0  # penalty per metre outside the cylinder, above the gate


class FreeFlightGoal(GoalConfig):
    """Goal 3: released with the string slack, PPM near hover; terminated on a taut string or outside the
    cone (apex at the anchor, vertical axis, ``cone_half_angle_deg``)."""

    release_depth_m: PositiveFloat = 2.0  # release point below the anchor, on its vertical
    release_radius_m: NonNeg = 0.05
    attitude_deg: NonNeg = 10.0
    rate_rad_s: NonNeg = 0.5
    ppm_spread_us: NonNeg = 50.0  # initial PPM = trim (hover) + U[-spread, spread] per channel
    taut_epsilon_m: PositiveFloat = 0.02
    cone_half_angle_deg: float = Field(default=15.0, gt=0.0, lt=90.0)
    upright_weight: float = 0.2  # per unit of body-z . world-z
    alive_bonus: float = 0.1
    crash_penalty: NonNeg = 0.0  # only good experience is stored: no terminal penalty by default


class WaypointGoal(FreeFlightGoal):
    """Next step: from a free-flight release, reach ``waypoint_m`` (world) and hover still there.
    Success: within ``hover_radius_m`` of it for ``hold_s`` without a break."""

    waypoint_m: Vec3 = (0.0, 0.0, 1.5)
    approach_weight: NonNeg = 1.0  # times exp(-distance / approach_scale_m): positive, so staying alive pays
    approach_scale_m: PositiveFloat = 0.3
    hover_weight: NonNeg = 1.0
    hover_radius_m: PositiveFloat = 0.1
    hover_speed_m_s: PositiveFloat = 0.2
    hold_s: PositiveFloat = 5.0
    climb_weight: float = 0.0


def unsafe(obs: Array, cfg: MavConfig, max_rate: float = np.inf, max_tilt_deg: float | None = None) -> Mask:
    """Floor contact, near the ceiling, at a wall, tumbling faster than ``max_rate`` (rad/s), tilted more
    than ``max_tilt_deg`` (body z from world z, as the rig's safety layer measures it), or a non-finite
    observation."""
    room, p = cfg.room, obs[:, POS]
    lo = np.asarray(room.box_min_m) + room.wall_margin_m
    hi = np.asarray(room.box_max_m) - room.wall_margin_m
    out = (p[:, :2] < lo[:2]).any(axis=1) | (p[:, :2] > hi[:2]).any(axis=1)
    out |= p[:, 2] - cfg.airframe.h_below_m < room.box_min_m[2]
    out |= p[:, 2] > room.box_max_m[2] - room.ceiling_margin_m
    out |= (obs[:, OMEGA] ** 2).sum(axis=1) > max_rate**2
    if max_tilt_deg is not None:
        with np.errstate(invalid="ignore"):  # a non-finite observation is unsafe below anyway
            out |= quat.tilt_rad(obs[:, QUAT].T) > math.radians(max_tilt_deg)
    return out | ~np.isfinite(obs).all(axis=1)


def distance_to_anchor(obs: Array, cfg: MavConfig) -> Array:
    """Distance (N,) from the string's attachment point (from the observed pose) to the anchor."""
    x, y, z, w = obs[:, QUAT].T
    h = cfg.string.attach_height_m
    body_z = np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], axis=1)
    e = obs[:, POS] + h * body_z - np.asarray(cfg.room.anchor_m)
    return np.sqrt((e * e).sum(axis=1))


def radial_distance(obs: Array, cfg: MavConfig) -> Array:
    """Horizontal distance (N,) of the observed position from the anchor's vertical."""
    d = obs[:, :2] - np.asarray(cfg.room.anchor_m[:2])
    return np.sqrt((d * d).sum(axis=1))


def hanging_height(cfg: MavConfig) -> float:
    """Height of the MAV hanging at rest straight below the anchor on the taut string."""
    return cfg.room.anchor_m[2] - cfg.string.length_m - cfg.string.attach_height_m


def gate_height(cfg: MavConfig, goal: CylinderClimbGoal) -> float:
    """Height above which goal 2's cylinder rule applies (default: cylinder meets the string sphere)."""
    if goal.gate_z_m is not None:
        return goal.gate_z_m
    drop = math.sqrt(max(cfg.string.length_m**2 - goal.radius_m**2, 0.0))
    return cfg.room.anchor_m[2] - drop - cfg.string.attach_height_m


def _common(obs: Array, prev_ppm: Array, cfg: MavConfig, goal: GoalConfig) -> tuple[Terms, Mask]:
    wear = np.abs(obs[:, PPM] - prev_ppm).mean(axis=1) / cfg.ppm_step_us
    crash = unsafe(obs, cfg, goal.max_rate_rad_s, goal.max_tilt_deg)
    return {"r_wear": -goal.wear_weight * wear, "r_crash": -goal.crash_penalty * crash}, crash


def string_climb(obs: Array, prev_ppm: Array, cfg: MavConfig, goal: StringClimbGoal) -> tuple[Terms, Mask]:
    """Goal 1: reward the height above hanging (and, if weighted, upward velocity)."""
    terms, done = _common(obs, prev_ppm, cfg, goal)
    z = obs[:, POS.start + 2]
    terms["r_height"] = goal.height_weight * np.maximum(z - hanging_height(cfg), 0.0)
    terms["r_climb"] = goal.climb_weight * obs[:, VEL.start + 2]
    return terms, done


def cylinder_climb(
    obs: Array, prev_ppm: Array, cfg: MavConfig, goal: CylinderClimbGoal
) -> tuple[Terms, Mask]:
    """Goal 2: height above the gate (and, if weighted, climbing) rewarded only inside the cylinder;
    outside it above the gate is penalised in proportion to the distance."""
    terms, done = _common(obs, prev_ppm, cfg, goal)
    over_gate = obs[:, POS.start + 2] - gate_height(cfg, goal)
    above = over_gate >= 0.0
    outside = np.maximum(radial_distance(obs, cfg) - goal.radius_m, 0.0)
    counts = above & (outside == 0.0)
    terms["r_height"] = goal.height_weight * over_gate * counts
    terms["r_climb"] = goal.climb_weight * obs[:, VEL.start + 2] * counts
    terms["r_outside"] = -goal.outside_weight * outside * above
    return terms, done


def _flight(obs: Array, prev_ppm: Array, cfg: MavConfig, goal: FreeFlightGoal) -> tuple[Terms, Mask]:
    """Free-flight terms and termination: leaning on the string (geometry) or leaving the cone."""
    terms, done = _common(obs, prev_ppm, cfg, goal)
    taut = distance_to_anchor(obs, cfg) >= cfg.string.length_m - goal.taut_epsilon_m
    depth = cfg.room.anchor_m[2] - obs[:, POS.start + 2]
    cone = radial_distance(obs, cfg) > depth * math.tan(math.radians(goal.cone_half_angle_deg))
    qx, qy = obs[:, QUAT.start], obs[:, QUAT.start + 1]
    terms["r_upright"] = goal.upright_weight * (1.0 - 2.0 * (qx * qx + qy * qy))
    terms["r_alive"] = np.full(obs.shape[0], goal.alive_bonus)
    return terms, done | taut | cone


def free_flight(obs: Array, prev_ppm: Array, cfg: MavConfig, goal: FreeFlightGoal) -> tuple[Terms, Mask]:
    """Goal 3: climb untethered, upright; terminated the moment the string would carry the MAV."""
    terms, done = _flight(obs, prev_ppm, cfg, goal)
    terms["r_climb"] = goal.climb_weight * obs[:, VEL.start + 2]
    return terms, done


def waypoint_distance(obs: Array, goal: WaypointGoal) -> Array:
    """Distance (N,) of the observed position from the waypoint."""
    return np.linalg.norm(obs[:, POS] - np.asarray(goal.waypoint_m), axis=1)


def at_waypoint(obs: Array, goal: WaypointGoal) -> Mask:
    """Within ``hover_radius_m`` of the waypoint (the hold that success counts)."""
    return waypoint_distance(obs, goal) <= goal.hover_radius_m


def waypoint(obs: Array, prev_ppm: Array, cfg: MavConfig, goal: WaypointGoal) -> tuple[Terms, Mask]:
    """Waypoint: reward being near the waypoint (positive everywhere, so ending the flight early never
    pays) and, more sharply, being still within about ``hover_radius_m`` of it."""
    terms, done = _flight(obs, prev_ppm, cfg, goal)
    dist = waypoint_distance(obs, goal)
    speed = np.linalg.norm(obs[:, VEL], axis=1)
    terms["r_approach"] = goal.approach_weight * np.exp(-dist / goal.approach_scale_m)
    terms["r_hover"] = goal.hover_weight * np.exp(
        -((dist / goal.hover_radius_m) ** 2 + (speed / goal.hover_speed_m_s) ** 2)
    )
    terms["r_climb"] = goal.climb_weight * obs[:, VEL.start + 2]
    return terms, done
