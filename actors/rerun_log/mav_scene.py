"""The MAV in 3-D: room, anchor, goal domain, body pose and wings, thrust, string by tension, trail.

Pose and PPM come from ``info`` (``obs_raw``: what motion capture sees, so the sim and the rig look
alike; ``ppm_us``, ``tension_mean_n``, ``dist_to_anchor_m``, the ``r_*`` reward terms). Thrust per wing
is only known in the sim (from the flapping frequency and the servo tilt); the rig draws none.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import rerun as rr
from numpy.typing import NDArray

from actors.rerun_log import draw
from actors.rerun_log.painter import (
    LINE,
    THIN,
    ScenePainter,
    StepView,
    Trails,
    info_row,
    name_series,
    tension_colour,
)
from envs.mav import goals
from envs.mav.config import MavConfig
from envs.mav.layout import OBS_DIM, POS, PPM, QUAT
from envs.mav.sim import MavSim
from envs.mav.tasks import GOALS, MavTask

Array = NDArray[np.float64]
ThrustFn = Callable[[int], tuple[Array, Array]]  # env k -> thrust (2,) N and tilt (2,) rad, (left, right)
THRUST_M_PER_N = 1.0  # arrow length per newton


def sim_thrust(sim: MavSim) -> ThrustFn:
    """Per-wing thrust and flap-plane tilt of env ``k`` from the sim's true actuator state."""

    def thrust(k: int) -> tuple[Array, Array]:
        s, p = sim.state, sim.params
        return np.maximum(p.c1[:, k] * s.f[:, k] + p.c2[:, k], 0.0), sim.cfg.airframe.kappa * s.delta[:, k]

    return thrust


def domain_wireframes(cfg: MavConfig, goal: goals.GoalConfig) -> list[Array]:
    """The goal's domain: the string's hemisphere (climb goals), the cylinder (goal 2), the cone (flight)."""
    anchor, room = np.asarray(cfg.room.anchor_m), cfg.room
    if isinstance(goal, goals.FreeFlightGoal):
        depth = anchor[2] - room.box_min_m[2]
        return draw.cone(anchor, math.radians(goal.cone_half_angle_deg), depth)
    strips = draw.hemisphere(anchor, cfg.string.length_m)
    if isinstance(goal, goals.CylinderClimbGoal):
        strips += draw.cylinder(anchor[:2], goal.radius_m, goals.gate_height(cfg, goal), anchor[2])
    return strips


def reward_term_names(cfg: MavConfig, goal: goals.GoalConfig) -> list[str]:
    """The names of the reward terms ``goal`` reports (its reward function run on a level, resting pose)."""
    spec = next(s for s in GOALS.values() if type(goal) is s.config)
    obs = np.zeros((1, OBS_DIM))
    obs[0, QUAT.stop - 1] = 1.0
    terms, _ = spec.reward(obs, np.zeros((1, 4)), cfg, goal)
    return sorted(terms)


def body_up(q: Array) -> Array:
    """World direction of body z for an ``xyzw`` quaternion."""
    x, y, z, w = q
    return np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])


class MavPainter(ScenePainter):
    """Paints one MAV env under ``<path>/mav/...`` and its series under ``<path>/series/...``."""

    def __init__(
        self, cfg: MavConfig, goal: goals.GoalConfig, trail_points: int = 300, thrust: ThrustFn | None = None
    ) -> None:
        self.cfg, self.goal, self.thrust = cfg, goal, thrust
        self.trails = Trails(trail_points)
        self.anchor = np.asarray(cfg.room.anchor_m)
        a = cfg.airframe
        self.tension_scale_n = 2.0 * a.mass_kg * cfg.gravity_m_s2
        self.wing_ac = np.array([[a.x_ac_m, a.l_y_m, a.l_z_m], [a.x_ac_m, -a.l_y_m, a.l_z_m]])
        self.terms = reward_term_names(cfg, goal)

    @classmethod
    def for_task(cls, task: MavTask, trail_points: int = 300) -> MavPainter:
        """A painter for a sim task: its config, goal and true wing thrust."""
        return cls(task.cfg, task.goal, trail_points, sim_thrust(task.sim))

    def setup(self, rec: rr.RecordingStream, path: str, k: int) -> None:
        """Room box, anchor, goal domain, body and wing shapes, series names."""
        room, a = self.cfg.room, self.cfg.airframe
        lo, hi = np.asarray(room.box_min_m), np.asarray(room.box_max_m)
        rec.log(f"{path}/mav/room", rr.Boxes3D(mins=[lo], sizes=[hi - lo], radii=THIN), static=True)
        rec.log(
            f"{path}/mav/anchor", rr.Points3D([self.anchor], radii=0.04, colors=[255, 200, 0]), static=True
        )
        rec.log(
            f"{path}/mav/domain",
            rr.LineStrips3D(domain_wireframes(self.cfg, self.goal), radii=THIN, colors=[90, 140, 255]),
            static=True,
        )
        span = a.l_y_m
        rec.log(
            f"{path}/mav/body/shape",
            rr.Boxes3D(
                centers=[[0.0, 0.0, 0.0], [a.x_ac_m, span / 2, a.l_z_m], [a.x_ac_m, -span / 2, a.l_z_m]],
                half_sizes=[[0.008, 0.008, 0.04], [0.03, span / 2, 0.002], [0.03, span / 2, 0.002]],
                colors=[[220, 220, 220], [255, 120, 0], [0, 180, 255]],
                fill_mode="solid",
            ),
            static=True,
        )
        name_series(rec, f"{path}/series/ppm_us", [f"ch{i + 1}" for i in range(4)])
        name_series(rec, f"{path}/series/reward_terms", self.terms)

    def episode(self, rec: rr.RecordingStream, path: str, k: int) -> None:
        """Start a fresh trail."""
        self.trails.clear(k)

    def step(self, rec: rr.RecordingStream, path: str, k: int, view: StepView) -> None:
        """Pose, string, thrust, trail; PPM, reward terms, altitude, tension, distance to anchor."""
        raw = info_row(view.info, "obs_raw", k)
        raw = np.asarray(view.obs[k], dtype=np.float64) if raw is None else raw
        p, q = raw[POS], raw[QUAT]
        rec.log(f"{path}/mav/body", rr.Transform3D(translation=p, quaternion=rr.Quaternion(xyzw=q)))
        tension = info_row(view.info, "tension_mean_n", k)
        tension_n = 0.0 if tension is None else float(tension)
        attach = p + self.cfg.string.attach_height_m * body_up(q)
        rec.log(
            f"{path}/mav/string",
            rr.LineStrips3D(
                [[self.anchor, attach]], radii=LINE, colors=tension_colour(tension_n, self.tension_scale_n)
            ),
        )
        rec.log(
            f"{path}/mav/trail", rr.LineStrips3D([self.trails.add(k, p)], radii=THIN, colors=[200, 80, 200])
        )
        if self.thrust is not None:
            thrust, tilt = self.thrust(k)
            vectors = THRUST_M_PER_N * thrust[:, None] * np.stack([np.sin(tilt), 0 * tilt, np.cos(tilt)], -1)
            rec.log(f"{path}/mav/body/thrust", rr.Arrows3D(origins=self.wing_ac, vectors=vectors, radii=THIN))
        ppm = info_row(view.info, "ppm_us", k)
        rec.log(f"{path}/series/ppm_us", rr.Scalars(raw[PPM] if ppm is None else ppm))
        self._log_terms(rec, path, k, view)
        rec.log(f"{path}/series/altitude_m", rr.Scalars(float(p[2])))
        rec.log(f"{path}/series/tension_n", rr.Scalars(tension_n))
        dist = info_row(view.info, "dist_to_anchor_m", k)
        if dist is not None:
            rec.log(f"{path}/series/dist_to_anchor_m", rr.Scalars(float(dist)))

    def _log_terms(self, rec: rr.RecordingStream, path: str, k: int, view: StepView) -> None:
        """The goal's reward terms as one multi-series entity."""
        present = [t for t in self.terms if t in view.info]
        if len(present) == len(self.terms):
            rec.log(f"{path}/series/reward_terms", rr.Scalars([float(view.info[t][k]) for t in self.terms]))
