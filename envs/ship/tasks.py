"""The ship tasks as one :class:`~envs.batched.BatchTask`: path planning, obstacle avoidance, docking.

:class:`ShipTask` composes the common ship part with an optional goal (``config.goal``) and optional
docks and range sensors (``config.obstacles``); the three registered tasks are three configurations of
it. The reward is ``objective_weights @ reward_vector``; both, and every term, are reported in ``info``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from envs.ship import container as model
from envs.ship.config import ShipTaskConfig
from envs.ship.geometry import body_to_world, hull_clearance, hull_outline, ray_distances
from envs.ship.layouts import generate
from envs.ship.scenarios import Scenario
from envs.ship.state_layout import (
    GOAL_OBS_NAMES,
    HEADING,
    MOTION_OBS_NAMES,
    POSE,
    POSITION,
    ROLL,
    RUDDER,
    SHAFT,
    SURGE,
    SWAY,
    YAW_RATE,
)

Array = NDArray[np.float64]
OBS_BOUND = 100.0  # observation box; values are normalised, so this is never reached in practice
_MPS_PER_RPM = 0.1047084  # straight-line equilibrium surge speed per shaft rpm (container_ship.md 3.x)


def wrap_angle(a: Array) -> Array:
    """Smallest signed angle, MSS ``ssa``: ``mod(a + pi, 2 pi) - pi``."""
    return np.mod(a + np.pi, 2 * np.pi) - np.pi


class ShipTask:
    """``num_envs`` container ships with a goal and/or docks (see the module docstring and README)."""

    def __init__(self, num_envs: int, config: ShipTaskConfig) -> None:
        if num_envs < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs}")
        self.num_envs, self.config = num_envs, config
        self._ship, self._goal, self._obstacles = config.ship, config.goal, config.obstacles
        self.x = np.tile([7.0, 0, 0, 0, 0, 0, 0, 0, 0, 70.0], (num_envs, 1))
        self.target = np.zeros((num_envs, 2))
        self.segments = np.zeros((num_envs, 0, 4))
        self.valid = np.zeros((num_envs, 0), bool)
        names: list[str] = []
        obs_names: list[str] = []
        if self._goal is not None:
            names += ["goal", "direction"]
            obs_names += GOAL_OBS_NAMES
        obs_names += MOTION_OBS_NAMES
        obs_names += ["shaft"] if self._ship.control_shaft else []
        if self._obstacles is not None:
            names += ["obstacle", "contact"]
            obs_names += [f"sensor_{s.name}" for s in self._obstacles.sensors]
            self._sensor_body = np.array([[s.x_m, s.y_m] for s in self._obstacles.sensors])
            self._sensor_angle = np.radians([s.angle_deg for s in self._obstacles.sensors])
            self._outline = hull_outline(model.L, model.B)
            self.readings = np.full((num_envs, len(self._obstacles.sensors)), self._obstacles.range_m)
        self.objective_names: tuple[str, ...] = (*names, "leave_map")
        unknown = sorted(set(config.weights) - set(self.objective_names))
        if unknown:
            raise ValueError(f"weights: unknown objective(s) {unknown}; this task has {self.objective_names}")
        self.objective_weights = np.array([config.weights.get(k, 1.0) for k in self.objective_names])
        self.observation_names: tuple[str, ...] = tuple(obs_names)
        act_dim = 2 if self._ship.control_shaft else 1
        self.single_action_space = spaces.Box(-1.0, 1.0, (act_dim,), np.float32)
        self.single_observation_space = spaces.Box(-OBS_BOUND, OBS_BOUND, (len(obs_names),), np.float32)

    def pinned_kwargs(self) -> dict[str, Any]:
        """Keyword arguments that rebuild this task whatever the defaults become: its whole config."""
        return {"config": self.config.model_dump(mode="json")}

    # ---------------------------------------------------------------- reset
    def reset(
        self, rows: NDArray[np.bool_], rng: np.random.Generator, options: dict[str, Any] | None = None
    ) -> None:
        """Re-initialise ``rows``: random start/target/layout, or ``options["scenario"]`` (one or a list)."""
        idx = np.flatnonzero(rows)
        if options and options.get("scenario") is not None:
            self._apply_scenarios(idx, options["scenario"])
        else:
            self._randomise(idx, rng)
        self._sense()

    def _randomise(self, idx: NDArray[np.intp], rng: np.random.Generator) -> None:
        k, start_cfg = len(idx), self._ship.start
        speed = rng.uniform(*start_cfg.speed_mps, k)
        if self._obstacles is not None:
            lay = generate(k, rng, self._obstacles)
            pose, self.target[idx] = lay.start, lay.target
            self._set_segments(idx, lay.segments, lay.valid)
        else:
            pose = np.stack(
                [rng.uniform(*start_cfg.x_m, k), rng.uniform(*start_cfg.y_m, k),
                 np.radians(rng.uniform(*start_cfg.heading_deg, k))], -1
            )  # fmt: skip
        if self._goal is not None and self._obstacles is None:
            dist, bearing = rng.uniform(*self._goal.target_distance_m, k), rng.uniform(-np.pi, np.pi, k)
            self.target[idx] = pose[:, :2] + dist[:, None] * np.stack([np.cos(bearing), np.sin(bearing)], -1)
        self._place(idx, pose, speed)

    def _apply_scenarios(self, idx: NDArray[np.intp], given: Any) -> None:
        items = list(given) if isinstance(given, list | tuple) else [given] * len(idx)
        if len(items) != len(idx):
            raise ValueError(
                f"options['scenario']: got {len(items)} scenarios for {len(idx)} envs being reset"
            )
        scen = [s if isinstance(s, Scenario) else Scenario.model_validate(s) for s in items]
        width = max(len(s.obstacles) for s in scen)
        if width and self._obstacles is None:
            raise ValueError("options['scenario'].obstacles: this task has no obstacle sensors (use Docking)")
        if self._obstacles is not None:
            segs, valid = np.zeros((len(idx), width, 4)), np.zeros((len(idx), width), bool)
            for i, s in enumerate(scen):
                segs[i, : len(s.obstacles)] = np.reshape(s.obstacles, (-1, 4))
                valid[i, : len(s.obstacles)] = True
            self._set_segments(idx, segs, valid)
        self.target[idx] = [[s.target.x, s.target.y] for s in scen]
        pose = np.array([[s.start.x, s.start.y, s.start.psi] for s in scen])
        self._place(idx, pose, np.array([s.start.u for s in scen]))

    def _place(self, idx: NDArray[np.intp], pose: Array, speed: Array) -> None:
        """Start ``idx`` at ``pose`` (x, y, psi), straight at ``speed`` with the matching shaft speed."""
        lo = self._ship.shaft_range_rpm[0]
        self.x[idx] = 0.0
        self.x[idx, SURGE], self.x[idx, POSE] = speed, pose
        self.x[idx, SHAFT] = np.clip(speed / _MPS_PER_RPM, lo, model.N_MAX_RPM)

    def _set_segments(self, idx: NDArray[np.intp], segments: Array, valid: NDArray[np.bool_]) -> None:
        """Give rows ``idx`` these segments, widening the padded arrays when needed."""
        width = segments.shape[1]
        if width > self.segments.shape[1]:
            grow = width - self.segments.shape[1]
            self.segments = np.pad(self.segments, ((0, 0), (0, grow), (0, 0)))
            self.valid = np.pad(self.valid, ((0, 0), (0, grow)))
        self.segments[idx], self.valid[idx] = 0.0, False
        self.segments[idx, :width], self.valid[idx, :width] = segments, valid

    # ---------------------------------------------------------------- step
    def step(self, action: Array) -> tuple[Array, NDArray[np.bool_], dict[str, NDArray[Any]]]:
        """Hold the command for one control period (RK4/Euler substeps), then score every ship."""
        ship = self._ship
        ui = np.empty((self.num_envs, 2))
        ui[:, 0] = action[:, 0] * model.DELTA_MAX
        if ship.control_shaft:
            lo, hi = ship.shaft_range_rpm
            ui[:, 1] = lo + (action[:, 1] + 1.0) * 0.5 * (hi - lo)
        else:
            ui[:, 1] = ship.shaft_rpm
        for _ in range(ship.substeps):
            self.x = model.step(self.x, ui, ship.substep_s, ship.integrator)
        self._sense()
        terms, info = self._score()
        vector = np.stack([terms[k] for k in self.objective_names], -1)
        info.update({f"reward_{k}": v for k, v in terms.items()})
        info["reward_vector"] = vector
        terminated = info["out_of_map"] | info.get("contact", np.zeros(self.num_envs, bool))
        if self._goal is not None and self._goal.terminate_on_success:
            terminated = terminated | info["success"]
        return vector @ self.objective_weights, terminated, info

    def _score(self) -> tuple[dict[str, Array], dict[str, NDArray[Any]]]:
        terms: dict[str, Array] = {}
        info: dict[str, NDArray[Any]] = {}
        if self._goal is not None:
            g = self._goal
            err, dist, d_dot, _ = self._goal_errors()
            if g.reward == "gaussian":
                inv = np.linalg.inv(np.array(g.covariance_m2))
                terms["goal"] = np.exp(-0.5 * np.einsum("ni,ij,nj->n", err, inv, err))
            else:
                terms["goal"] = (dist < g.boundary_radius_m).astype(float)
            info["distance_m"], info["success"] = dist, dist < g.success_radius_m
            terms["goal"] = terms["goal"] + g.success_bonus * info["success"]
            terms["direction"] = -g.direction_weight * d_dot / self._ship.speed_scale_mps
        if self._obstacles is not None:
            o = self._obstacles
            per_sensor = np.where(
                self.readings < o.range_m, -np.exp(-0.5 * (self.readings / o.sigma_m) ** 2), 0.0
            )
            info.update({f"reward_obstacle_{s.name}": per_sensor[:, i] for i, s in enumerate(o.sensors)})
            clearance = hull_clearance(
                self.x[:, POSITION], self.x[:, HEADING], self._outline, self.segments, self.valid
            )
            info["clearance_m"], info["contact"] = clearance, clearance < o.contact_margin_m
            terms["obstacle"] = per_sensor.sum(axis=1)
            terms["contact"] = -o.contact_penalty * info["contact"]
        info["out_of_map"] = np.any(np.abs(self.x[:, POSITION]) > self._ship.map_half_size_m, axis=1)
        terms["leave_map"] = -self._ship.leave_map_penalty * info["out_of_map"]
        return terms, info

    # ---------------------------------------------------------------- sensing
    def _goal_errors(self) -> tuple[Array, Array, Array, Array]:
        """Position error (N, 2), distance, its rate of change d-dot (m/s) and heading error (rad)."""
        x = self.x
        err = self.target - x[:, POSITION]
        dist = np.hypot(err[:, 0], err[:, 1])
        cos_psi, sin_psi, cos_phi = np.cos(x[:, HEADING]), np.sin(x[:, HEADING]), np.cos(x[:, ROLL])
        north = cos_psi * x[:, SURGE] - sin_psi * cos_phi * x[:, SWAY]
        east = sin_psi * x[:, SURGE] + cos_psi * cos_phi * x[:, SWAY]
        d_dot = -(err[:, 0] * north + err[:, 1] * east) / np.maximum(dist, 1e-9)
        psi_err = wrap_angle(np.arctan2(err[:, 1], err[:, 0]) - x[:, HEADING])
        return err, dist, d_dot, psi_err

    def _sense(self) -> None:
        """Update the range-sensor readings (m) of every ship."""
        if self._obstacles is None:
            return
        origin = body_to_world(self.x[:, POSITION], self.x[:, HEADING], self._sensor_body)
        angle = self.x[:, HEADING, None] + self._sensor_angle[None, :]
        self.readings = ray_distances(origin, angle, self.segments, self.valid, self._obstacles.range_m)

    def observe(self) -> NDArray[np.float32]:
        """Normalised observation ``(N, len(observation_names))`` (see README for the table)."""
        ship, x = self._ship, self.x
        parts: list[Array] = []
        if self._goal is not None:
            err, _, d_dot, psi_err = self._goal_errors()
            parts += [
                err / ship.position_scale_m,
                (d_dot / ship.speed_scale_mps)[:, None],
                (psi_err / np.pi)[:, None],
            ]
        parts.append(
            np.stack(
                [x[:, SURGE] / ship.speed_scale_mps, x[:, SWAY] / ship.speed_scale_mps,
                 x[:, YAW_RATE] * model.L / ship.speed_scale_mps, x[:, RUDDER] / model.DELTA_MAX], -1
            )
        )  # fmt: skip
        if ship.control_shaft:
            parts.append(x[:, SHAFT, None] / model.N_MAX_RPM)
        if self._obstacles is not None:
            parts.append(self.readings / self._obstacles.range_m)
        return np.clip(np.concatenate(parts, axis=1), -OBS_BOUND, OBS_BOUND).astype(np.float32)
