"""The MAV goals as :class:`envs.batched.BatchTask` s: episode starts, observation view, reward, info."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from envs.batched import Info
from envs.mav import goals, quat
from envs.mav.config import MavConfig
from envs.mav.goals import CylinderClimbGoal, FreeFlightGoal, GoalConfig, StringClimbGoal, WaypointGoal
from envs.mav.layout import ACT_DIM, OBS_DIM
from envs.mav.normalise import ObservationNormaliser
from envs.mav.sim import InitialState, MavSim

Array = NDArray[np.float64]
RewardFn = Callable[[Array, Array, MavConfig, Any], tuple[goals.Terms, NDArray[np.bool_]]]
StartFn = Callable[[MavSim, Any, int, np.random.Generator], InitialState]
AtGoalFn = Callable[[Array, Any], NDArray[np.bool_]]


def hanging_start(sim: MavSim, goal: StringClimbGoal, n: int, rng: np.random.Generator) -> InitialState:
    """Hanging at rest on the taut string, a small random swing offset, PPM at trim."""
    offset_xy = rng.uniform(-goal.swing_m, goal.swing_m, size=(2, n))
    zero = np.zeros((3, n))
    return InitialState(None, None, zero, zero, np.tile(sim.cast.trim, (n, 1)), hang_xy=offset_xy)


def release_start(sim: MavSim, goal: FreeFlightGoal, n: int, rng: np.random.Generator) -> InitialState:
    """Released below the anchor with the string slack, small attitude and rates, PPM near trim (hover)."""
    anchor = np.asarray(sim.cfg.room.anchor_m)[:, None]
    p = anchor + np.zeros((3, n))
    p[:2] += rng.uniform(-goal.release_radius_m, goal.release_radius_m, size=(2, n))
    p[2] -= goal.release_depth_m
    q = quat.from_rotation_vector(np.radians(rng.uniform(-goal.attitude_deg, goal.attitude_deg, size=(3, n))))
    w = rng.uniform(-goal.rate_rad_s, goal.rate_rad_s, size=(3, n))
    jitter = rng.uniform(-goal.ppm_spread_us, goal.ppm_spread_us, size=(n, 4))
    ppm = np.clip(sim.cast.trim + jitter, sim.cast.lo, sim.cast.hi)
    if sim.cast.envelope is not None:  # the rig's PPM is whole microseconds
        ppm = np.rint(ppm)
    return InitialState(p, q, np.zeros((3, n)), w, ppm)


@dataclass(frozen=True)
class GoalSpec:
    """What distinguishes one goal: its config class, episode start and reward/termination function.
    With ``at_goal``, the episode succeeds (``info["success"]``) once it has been at the goal for the
    goal config's ``hold_s`` without a break."""

    config: type[GoalConfig]
    start: StartFn
    reward: RewardFn
    at_goal: AtGoalFn | None = None


GOALS: dict[str, GoalSpec] = {
    "string_climb": GoalSpec(StringClimbGoal, hanging_start, goals.string_climb),
    "cylinder_climb": GoalSpec(CylinderClimbGoal, hanging_start, goals.cylinder_climb),
    "free_flight": GoalSpec(FreeFlightGoal, release_start, goals.free_flight),
    "waypoint": GoalSpec(WaypointGoal, release_start, goals.waypoint, goals.at_waypoint),
}


class MavTask:
    """N MAVs pursuing one goal; implements :class:`envs.batched.BatchTask`.

    ``observation="normalised"`` (default) gives the network view, ``"raw"`` the rig units; the raw
    values are always in ``info["obs_raw"]``. The true state is in ``info["true_*"]`` (diagnostics only).
    """

    def __init__(
        self,
        num_envs: int,
        goal_name: str,
        *,
        config: MavConfig | dict[str, Any] | None = None,
        goal: GoalConfig | dict[str, Any] | None = None,
        observation: Literal["normalised", "raw"] = "normalised",
        randomise: bool | None = None,
    ) -> None:
        cfg = config if isinstance(config, MavConfig) else MavConfig.model_validate(config or {})
        if randomise is not None:
            cfg = cfg.model_copy(
                update={"randomisation": cfg.randomisation.model_copy(update={"enabled": randomise})}
            )
            cfg = MavConfig.model_validate(cfg.model_dump())
        if observation not in ("normalised", "raw"):
            raise ValueError(f"observation must be 'normalised' or 'raw', got {observation!r}")
        self.spec = GOALS[goal_name]
        self.goal = (
            goal if isinstance(goal, self.spec.config) else self.spec.config.model_validate(goal or {})
        )
        self.cfg = cfg
        self.num_envs = num_envs
        self.sim = MavSim(num_envs, cfg)
        self.normaliser = ObservationNormaliser(cfg)
        self.raw_observation = observation == "raw"
        bound = np.inf if self.raw_observation else self.normaliser.clip
        self.single_observation_space = spaces.Box(-bound, bound, (OBS_DIM,), np.float32)
        self.single_action_space = spaces.Box(-1.0, 1.0, (ACT_DIM,), np.float32)
        self.held_s = np.zeros(num_envs)  # time at the goal without a break (goals with ``at_goal``)

    def pinned_kwargs(self) -> dict[str, Any]:
        """Keyword arguments that rebuild this task whatever the defaults become: its whole config (the
        randomisation switch folded in), its goal and its observation view."""
        return {
            "config": self.cfg.model_dump(mode="json"),
            "goal": self.goal.model_dump(mode="json"),
            "observation": "raw" if self.raw_observation else "normalised",
        }

    def reset(self, rows: NDArray[np.bool_], rng: np.random.Generator) -> None:
        """Start new episodes (fresh randomised parameters) in ``rows``."""
        n = int(rows.sum())
        if n:
            self.sim.reset(rows, rng, self.spec.start(self.sim, self.goal, n, rng))
            self.held_s[rows] = 0.0

    def step(self, action: Array) -> tuple[Array, NDArray[np.bool_], Info]:
        """One control period; reward terms and string statistics in ``info``."""
        prev_ppm = self.sim.ppm.copy()
        stats = self.sim.step(action)
        raw = self.sim.observe_raw()
        terms, terminated = self.spec.reward(raw, prev_ppm, self.cfg, self.goal)
        reward = np.sum(list(terms.values()), axis=0)
        s, phys = self.sim.state, self.sim.physics
        info: Info = {
            "ppm_us": self.sim.ppm.copy(),
            "wear_us": self.sim.wear.copy(),
            "tension_mean_n": stats.tension_mean,
            "tension_max_n": stats.tension_max,
            "taut_fraction": stats.taut_fraction,
            "lean_ratio": stats.lean_ratio,
            "dist_to_anchor_m": goals.distance_to_anchor(raw, self.cfg),
            "obs_raw": raw,
            **terms,
            "true_p": s.p.T.copy(),
            "true_q": s.q.T.copy(),
            "true_v": s.v.T.copy(),
            "true_w": s.w.T.copy(),
            "true_acc": phys.acc.T.copy(),
            "true_alpha": phys.alpha.T.copy(),
        }
        if self.spec.at_goal is not None:
            assert isinstance(self.goal, WaypointGoal), "the waypoint is the one goal with at_goal and hold_s"
            at = self.spec.at_goal(raw, self.goal)
            self.held_s = np.where(at, self.held_s + 1.0 / self.cfg.control_hz, 0.0)
            info["held_s"] = self.held_s.copy()
            info["success"] = self.held_s >= self.goal.hold_s - 1e-9
        return reward, terminated, info

    def observe(self) -> NDArray[np.float32]:
        """Current observations ``(N, 23)`` in the configured view."""
        raw = self.sim.observe_raw()
        return raw.astype(np.float32) if self.raw_observation else self.normaliser.normalise(raw)
