"""Batched cycle-averaged 6-DOF physics of N tethered flapping-wing MAVs (spec §2, §3).

State arrays are component-major, ``(k, N)``. One :meth:`MavPhysics.substep` advances every MAV by
``substep_s`` with semi-implicit Euler (velocities first from the forces, then position from the new
velocity, then attitude by the exponential map): the string, the floor contact and the servo slew limit
are non-smooth, which is why the spec prefers this to ``envs.integrate.rk4``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import NDArray

from envs.mav import quat
from envs.mav.config import MavConfig
from envs.mav.params import MavParams

Array = NDArray[np.float64]


@dataclass
class MavState:
    """True state of N MAVs: position, velocity (world), attitude ``q`` (body->world, xyzw), body rates,
    flapping frequencies (Hz) and wing tilts (rad) with their rates, wings ordered (left, right)."""

    p: Array  # (3, N)
    v: Array  # (3, N)
    q: Array  # (4, N)
    w: Array  # (3, N)
    f: Array  # (2, N)
    delta: Array  # (2, N)
    delta_dot: Array  # (2, N)

    @classmethod
    def zeros(cls, num_envs: int) -> MavState:
        """N MAVs at the origin, level, at rest, motors off."""
        s = cls(
            **{
                f.name: np.zeros((4 if f.name == "q" else 3 if f.name in "pvw" else 2, num_envs))
                for f in fields(cls)
            }
        )
        s.q[3] = 1.0
        return s

    def copy(self) -> MavState:
        """A deep copy."""
        return MavState(**{f.name: getattr(self, f.name).copy() for f in fields(self)})


def _cross(a: tuple[Array, Array, Array], b: tuple[Array, Array, Array]) -> tuple[Array, Array, Array]:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


class MavPhysics:
    """Forces, moments and integration for one :class:`MavParams` batch; mutates ``state`` in place.

    After each substep ``tension`` (N,), ``string_lift`` (N,, vertical string force), ``acc`` (3, N,
    world, kinematic) and ``alpha`` (3, N, body) hold the values used for that substep.
    """

    def __init__(self, cfg: MavConfig, params: MavParams, state: MavState) -> None:
        self.cfg = cfg
        self.params = params
        self.state = state
        self.dt = cfg.substep_s
        self.g = cfg.gravity_m_s2
        self.anchor = np.asarray(cfg.room.anchor_m)[:, None]
        n = params.mass.shape[0]
        self.tension = np.zeros(n)
        self.string_lift = np.zeros(n)  # vertical component of the string force
        self.acc = np.zeros((3, n))
        self.alpha = np.zeros((3, n))
        self.refresh()

    def refresh(self) -> None:
        """Recompute the derived per-env coefficients; call after the parameters change."""
        p, a, room, dt = self.params, self.cfg.airframe, self.cfg.room, self.dt
        self._motor_alpha = 1.0 - np.exp(-dt / p.tau_motor)
        self._servo_k = p.servo_omega**2
        self._servo_c = 2.0 * p.servo_zeta * p.servo_omega
        side = np.array([1.0, -1.0])[:, None]
        self._rx = a.x_ac_m - p.com_offset[0] + np.zeros((2, 1))
        self._ry = side * p.l_y - p.com_offset[1]
        self._rz = p.l_z + np.zeros((2, 1))
        self._r_att = (-p.com_offset[0], -p.com_offset[1], p.attach_height)
        self._drag = 0.5 * a.air_density_kg_m3 * p.drag_area
        self._inv_mass = 1.0 / p.mass
        self._trim_per_thrust = p.moment_dist / (p.mass * self.g)  # trim moment at hover thrust
        self._floor_k = room.floor_stiffness_n_per_m
        self._floor_c = 2.0 * room.floor_damping_ratio * np.sqrt(room.floor_stiffness_n_per_m * p.mass)

    def targets(self, motor_u: Array, servo_s: Array) -> tuple[Array, Array]:
        """Steady-state flapping frequencies and servo tilt commands ``(2, N)`` for actuator commands
        ``motor_u`` in [0, 1] and ``servo_s`` in [-1, 1], both ``(N, 2)``."""
        p, u_dead = self.params, self.cfg.airframe.u_dead
        u = motor_u.T
        sag = 1.0 - p.r_sag * u.mean(axis=0)
        f_ss = p.freq_gain * np.maximum(0.0, (u - u_dead) / (1.0 - u_dead)) * sag
        return f_ss, p.delta_0 + p.delta_max * servo_s.T

    def substep(self, f_ss: Array, delta_cmd: Array) -> None:
        """Advance every MAV by one substep towards the actuator targets (see :meth:`targets`)."""
        s, p, dt = self.state, self.params, self.dt
        s.f += self._motor_alpha * (f_ss - s.f)
        s.delta_dot += dt * (self._servo_k * (delta_cmd - s.delta) - self._servo_c * s.delta_dot)
        np.clip(
            s.delta_dot,
            -self.cfg.airframe.servo_rate_max_rad_s,
            self.cfg.airframe.servo_rate_max_rad_s,
            out=s.delta_dot,
        )
        s.delta += dt * s.delta_dot

        rot = quat.rotation_matrix(s.q)
        force_b, moment_b = self._wing_loads(rot)
        tension, force_t, moment_t = self._string(rot)
        v = s.v
        speed = np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
        force_w = np.einsum("ijn,jn->in", rot, force_b) + force_t + p.force_dist - (self._drag * speed) * v
        acc = force_w * self._inv_mass
        acc[2] -= self.g
        penetration = np.maximum(0.0, self.cfg.airframe.h_below_m - s.p[2])
        acc[2] += (
            self._floor_k * penetration - self._floor_c * np.where(penetration > 0.0, v[2], 0.0)
        ) * self._inv_mass
        torque = moment_b + moment_t - p.rot_damping * s.w
        # the gyroscopic term at the midpoint rate (one predictor step): explicit Euler on w x Jw
        # pumps energy into fast tumbles; this keeps the error O(dt^3) per substep for the cost of a cross
        w_mid = s.w + (0.5 * dt) * (torque - self._gyro(s.w)) / p.inertia
        alpha = (torque - self._gyro(w_mid)) / p.inertia

        s.v += dt * acc
        s.w += dt * alpha
        s.p += dt * s.v
        s.q[:] = quat.normalised(quat.multiply(s.q, quat.from_rotation_vector(dt * s.w)))
        self.tension, self.string_lift, self.acc, self.alpha = tension, force_t[2], acc, alpha

    def _gyro(self, w: Array) -> Array:
        """Gyroscopic moment ``w x (J w)`` (3, N)."""
        jw = self.params.inertia * w
        return np.array(_cross((w[0], w[1], w[2]), (jw[0], jw[1], jw[2])))

    def _wing_loads(self, rot: Array) -> tuple[Array, Array]:
        """Thrust plus flapping counter-force of both wings: body force and moment about the CoM, including
        the trim disturbance moment (``moment_dist`` at hover thrust, zero with the wings idle)."""
        s, p = self.state, self.params
        thrust = np.maximum(p.c1 * s.f + p.c2, 0.0)
        tilt = self.cfg.airframe.kappa * s.delta
        vb = np.einsum("ijn,in->jn", rot, s.v)
        rx = self._rx + self.cfg.airframe.l_w_m * np.sin(s.delta) if self.cfg.airframe.l_w_m else self._rx
        r = (rx, self._ry, self._rz)
        rot_vel = _cross((s.w[0], s.w[1], s.w[2]), r)
        fx = thrust * np.sin(tilt) - s.f * p.beta[0] * (vb[0] + rot_vel[0])
        fy = -s.f * p.beta[1] * (vb[1] + rot_vel[1])
        fz = thrust * np.cos(tilt) - s.f * p.beta[2] * (vb[2] + rot_vel[2])
        m = _cross(r, (fx, fy, fz))
        force = np.array([fx[0] + fx[1], fy[0] + fy[1], fz[0] + fz[1]])
        moment = np.array([m[0][0] + m[0][1], m[1][0] + m[1][1], m[2][0] + m[2][1]])
        moment += self._trim_per_thrust * (thrust[0] + thrust[1])  # unmodelled trim: scales with thrust
        return force, moment

    def _string(self, rot: Array) -> tuple[Array, Array, Array]:
        """Unilateral spring-damper from the anchor: tension (N,), world force, body moment."""
        s, p = self.state, self.params
        r_att = self._r_att
        e = s.p + np.einsum("ijn,jn->in", rot, np.array(r_att)) - self.anchor
        d = np.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
        u = e / np.maximum(d, 1e-9)
        v_att = s.v + np.einsum("ijn,jn->in", rot, np.array(_cross((s.w[0], s.w[1], s.w[2]), r_att)))
        rate = u[0] * v_att[0] + u[1] * v_att[1] + u[2] * v_att[2]
        tension = np.where(
            d > p.string_length, np.maximum(0.0, p.string_k * (d - p.string_length) + p.string_c * rate), 0.0
        )
        ub = np.einsum("ijn,in->jn", rot, u)
        moment = np.array(_cross(r_att, (ub[0], ub[1], ub[2]))) * -tension
        return tension, -tension * u, moment

    def distance_to_anchor(self) -> Array:
        """Distance (N,) from the string's attachment point to the anchor."""
        rot = quat.rotation_matrix(self.state.q)
        e = self.state.p + np.einsum("ijn,jn->in", rot, np.array(self._r_att)) - self.anchor
        return np.sqrt(np.einsum("in,in->n", e, e))
