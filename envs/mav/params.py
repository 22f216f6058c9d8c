"""Per-env physical parameters as ``(N,)`` / ``(k, N)`` arrays, and their per-episode randomisation."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from envs.mav.config import NOMINAL_MASS_KG, MavConfig

Array = NDArray[np.float64]


@dataclass
class MavParams:
    """Everything the physics, the actuators and the mocap model need, one column per env.

    Wing arrays are ``(2, N)`` (left, right); vectors ``(3, N)``; scalars ``(N,)``. Latencies are in
    substeps (action) and mocap ticks (mocap).
    """

    mass: Array
    inertia: Array  # (3, N) principal moments
    com_offset: Array  # (2, N) CoM x, y in the body frame
    l_z: Array
    l_y: Array
    c1: Array  # (2, N) thrust coefficients incl. thrust_scale and the nominal-mass scaling
    c2: Array  # (2, N)
    freq_gain: Array  # (2, N) k_bat * k_mot * f_max, Hz at full command
    r_sag: Array
    tau_motor: Array
    servo_omega: Array
    servo_zeta: Array
    delta_max: Array  # rad
    delta_0: Array  # (2, N) rad
    beta: Array  # (3, N) flapping counter-force per wing, N s / (m Hz)
    drag_area: Array
    rot_damping: Array  # (3, N) body rotational damping, N m s / rad
    string_k: Array
    string_c: Array  # damping, N s / m, from the damping ratio
    string_length: Array
    attach_height: Array
    force_dist: Array  # (3, N) world
    moment_dist: Array  # (3, N) body, at hover thrust (trim error; scales with thrust)
    action_latency: NDArray[np.int64]  # substeps
    mocap_latency: NDArray[np.int64]  # mocap ticks
    sigma_pos: Array
    sigma_rot: Array

    @classmethod
    def nominal(cls, cfg: MavConfig, num_envs: int) -> MavParams:
        """Every env at the config's nominal values (what randomisation-off gives)."""
        zeros: dict[str, Any] = {f.name: np.zeros(_shape(f.name, num_envs)) for f in fields(cls)}
        p = cls(**zeros)
        p.action_latency = p.action_latency.astype(np.int64)
        p.mocap_latency = p.mocap_latency.astype(np.int64)
        _fill(p, cfg, np.ones(num_envs, bool), None)
        return p


_WING = {"com_offset", "c1", "c2", "freq_gain", "delta_0"}
_VEC3 = {"inertia", "beta", "rot_damping", "force_dist", "moment_dist"}


def _shape(name: str, n: int) -> tuple[int, ...]:
    return (2, n) if name in _WING else (3, n) if name in _VEC3 else (n,)


def sample(params: MavParams, cfg: MavConfig, rows: NDArray[np.bool_], rng: np.random.Generator) -> None:
    """Redraw the parameters of the envs selected by ``rows`` (nominal if randomisation is off)."""
    _fill(params, cfg, rows, rng if cfg.randomisation.enabled else None)


def _fill(p: MavParams, cfg: MavConfig, rows: NDArray[np.bool_], rng: np.random.Generator | None) -> None:
    n = int(rows.sum())
    r = cfg.randomisation
    a = cfg.airframe

    def draw(span: tuple[float, float], *shape: int) -> Array:
        """Uniform draw of shape ``(*shape, n)``."""
        assert rng is not None
        return rng.uniform(span[0], span[1], size=(*shape, n))

    def scale(span: tuple[float, float], *shape: int) -> Array | float:
        return 1.0 if rng is None else draw(span, *shape)

    def absolute(span: tuple[float, float], nominal: float, *shape: int) -> Array | float:
        return nominal if rng is None else draw(span, *shape)

    def offset(span: tuple[float, float], *shape: int) -> Array | float:
        return 0.0 if rng is None else draw(span, *shape)

    mass = a.mass_kg * scale(r.mass_scale)
    p.mass[rows] = mass
    p.inertia[:, rows] = np.asarray(a.inertia_kg_m2)[:, None] * scale(r.inertia_scale, 3)
    p.com_offset[:, rows] = np.asarray(a.com_offset_m)[:, None] + offset(r.com_offset_m, 2)
    p.l_z[rows] = absolute(r.l_z_m, a.l_z_m)
    p.l_y[rows] = absolute(r.l_y_m, a.l_y_m)
    thrust = (a.mass_kg / NOMINAL_MASS_KG) * scale(r.thrust_scale, 2) * np.ones((2, n))
    p.c1[:, rows] = a.c1_n_per_hz * thrust
    p.c2[:, rows] = a.c2_n * thrust
    k_bat = absolute(r.k_bat, a.k_bat)
    p.freq_gain[:, rows] = a.f_max_hz * k_bat * scale(r.motor_gain_scale, 2) * np.ones((2, n))
    p.r_sag[rows] = absolute(r.r_sag, a.r_sag)
    p.tau_motor[rows] = absolute(r.tau_motor_s, a.tau_motor_s)
    p.servo_omega[rows] = absolute(r.servo_omega_rad_s, a.servo_omega_rad_s)
    p.servo_zeta[rows] = absolute(r.servo_zeta, a.servo_zeta)
    p.delta_max[rows] = math.radians(a.delta_max_deg) * scale(r.delta_max_scale)
    p.delta_0[:, rows] = np.radians(np.asarray(a.delta_0_deg)[:, None] + offset(r.delta_0_offset_deg, 2))
    log_beta = (math.log(r.beta_scale[0]), math.log(r.beta_scale[1]))
    beta_scale = 1.0 if rng is None else np.exp(draw(log_beta, 3))
    p.beta[:, rows] = np.asarray(a.beta_n_s_per_m_hz)[:, None] * beta_scale
    p.drag_area[rows] = a.drag_area_m2 * scale(r.drag_area_scale)
    p.rot_damping[:, rows] = np.asarray(a.rot_damping_n_m_s)[:, None] * scale(r.rot_damping_scale, 3)
    s = cfg.string
    p.string_k[rows] = k = absolute(r.string_stiffness_n_per_m, s.stiffness_n_per_m)
    zeta = absolute(r.string_damping_ratio, s.damping_ratio)
    p.string_c[rows] = 2.0 * zeta * np.sqrt(k * mass)
    p.string_length[rows] = s.length_m + offset(r.string_length_offset_m)
    p.attach_height[rows] = s.attach_height_m + offset(r.attach_height_offset_m)
    d = cfg.disturbance
    p.force_dist[:, rows] = _vector(d.force_n, r.disturbance_force_n, n, rng)
    p.moment_dist[:, rows] = _vector(d.moment_n_m, r.disturbance_moment_n_m, n, rng)
    act_latency = absolute(r.action_latency_s, cfg.action.latency_s)
    p.action_latency[rows] = np.rint(np.asarray(act_latency) / cfg.substep_s).astype(np.int64)
    mocap_latency = absolute(r.mocap_latency_s, cfg.mocap.latency_s)
    p.mocap_latency[rows] = np.rint(np.asarray(mocap_latency) * cfg.mocap.rate_hz).astype(np.int64)
    p.sigma_pos[rows] = absolute(r.sigma_pos_m, cfg.mocap.sigma_pos_m)
    p.sigma_rot[rows] = absolute(r.sigma_rot_rad, cfg.mocap.sigma_rot_rad)


def _vector(
    nominal: tuple[float, float, float], span: tuple[float, float], n: int, rng: np.random.Generator | None
) -> Array:
    """The nominal vector, or (randomised) a random direction with a magnitude drawn from ``span``."""
    if rng is None:
        return np.asarray(nominal)[:, None] * np.ones(n)
    direction = rng.standard_normal((3, n))
    direction /= np.maximum(np.linalg.norm(direction, axis=0), 1e-12)
    return direction * rng.uniform(span[0], span[1], size=n)
