"""One control period of N tethered MAVs: PPM cast, action latency, physics substeps, mocap (spec §3).

:class:`MavSim` is the part shared by every goal and by the rig emulator: it owns the parameters, the
true state, the PPM channels and the mocap estimator, and knows nothing about rewards.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from envs.mav import quat
from envs.mav.config import MavConfig
from envs.mav.layout import OBS_DIM, PPM
from envs.mav.mocap import MocapEstimator, noisy_pose
from envs.mav.params import MavParams, sample
from envs.mav.physics import MavPhysics, MavState
from envs.mav.ppm import PpmCast

Array = NDArray[np.float64]


@dataclass
class InitialState:
    """Start of an episode for ``n`` envs: pose, velocity, body rates (component-major) and PPM (n, 4).
    Motors start at the steady frequency of ``ppm`` and the wings at their commanded tilt. With
    ``hang_xy`` (2, n) set, ``p`` and ``q`` are ignored: each env starts hanging at rest on its own
    (randomised) string, see :meth:`MavSim.hanging_pose`."""

    p: Array | None
    q: Array | None
    v: Array
    w: Array
    ppm: Array
    hang_xy: Array | None = None


@dataclass
class StepStats:
    """Per-env string statistics over one control period (for ``info``, never the observation)."""

    tension_mean: Array
    tension_max: Array
    taut_fraction: Array
    lean_ratio: Array  # mean vertical string force / (m g)


class MavSim:
    """N MAVs with actuators, string and motion capture, stepped one control period at a time."""

    def __init__(self, num_envs: int, cfg: MavConfig) -> None:
        self.cfg = cfg
        self.num_envs = num_envs
        self.params = MavParams.nominal(cfg, num_envs)
        self.state = MavState.zeros(num_envs)
        self.physics = MavPhysics(cfg, self.params, self.state)
        self.cast = PpmCast(cfg.action, cfg.control_hz)
        self.mocap = MocapEstimator(num_envs, cfg.mocap)
        self.ppm = np.tile(self.cast.trim, (num_envs, 1))
        self.ppm_delta = np.zeros((num_envs, 4))  # each channel's last change (the motor-reversal hold)
        self.wear = np.zeros((num_envs, 4))
        self._f_ss = np.zeros((2, num_envs))
        self._delta_cmd = np.zeros((2, num_envs))
        depth = cfg.max_action_latency_steps + 1
        self._history = np.zeros((depth, 4, num_envs))  # actuator targets (f_ss, delta_cmd) of past steps
        self._cols = np.arange(num_envs)
        self._rng = np.random.default_rng(0)
        frame = cfg.action.ppm_frame_s
        self._frame_phase = np.zeros(num_envs)  # where in its PPM frame each env's next command lands
        self._frame_advance = (1.0 / cfg.control_hz / frame) % 1.0 if frame > 0 else 0.0

    def reset(self, rows: NDArray[np.bool_], rng: np.random.Generator, init: InitialState) -> None:
        """Redraw the parameters of ``rows`` and start them from ``init``; ``rng`` also drives mocap noise."""
        self._rng = rng
        sample(self.params, self.cfg, rows, rng)
        self.physics.refresh()
        s = self.state
        if init.hang_xy is not None:
            p, q = self.hanging_pose(init.hang_xy, rows)
        elif init.p is not None and init.q is not None:
            p, q = init.p, init.q
        else:
            raise ValueError("an InitialState needs p and q, or hang_xy")
        s.p[:, rows], s.q[:, rows], s.v[:, rows], s.w[:, rows] = p, q, init.v, init.w
        self.ppm[rows] = init.ppm
        self.ppm_delta[rows] = 0.0
        if self.cfg.randomisation.enabled:
            self._frame_phase[rows] = rng.uniform(0.0, 1.0, int(rows.sum()))
        self.wear[rows] = 0.0
        f_ss, delta_cmd = self._targets(self.ppm)
        self._f_ss[:, rows], self._delta_cmd[:, rows] = f_ss[:, rows], delta_cmd[:, rows]
        self._history[:, :2, rows], self._history[:, 2:, rows] = f_ss[:, rows], delta_cmd[:, rows]
        s.f[:, rows], s.delta[:, rows], s.delta_dot[:, rows] = f_ss[:, rows], delta_cmd[:, rows], 0.0
        w0 = init.w if self.mocap.body_frame else np.einsum("ijn,jn->in", quat.rotation_matrix(q), init.w)
        self.mocap.reset(rows, p, q, init.v, w0)

    def _targets(self, ppm: Array) -> tuple[Array, Array]:
        act = self.cast.actuators_us(ppm)
        return self.physics.targets(self.cast.motor_fraction(act), self.cast.servo_fraction(act))

    def step(self, action: Array) -> StepStats:
        """Apply ``action`` (N, 4) to the PPM, then run one control period of substeps and mocap ticks.

        Each PPM reaches the actuators after the env's action latency (zero-order hold), which may span
        several control periods.
        """
        cfg, p = self.cfg, self.params
        new_ppm = self.cast.step(self.ppm, self.ppm_delta, action)
        self.ppm_delta = new_ppm - self.ppm
        self.wear += np.abs(self.ppm_delta)
        self.ppm = new_ppm
        self._history = np.roll(self._history, 1, axis=0)
        self._history[0, :2], self._history[0, 2:] = self._targets(new_ppm)
        # each env switches once per period, at latency mod period, to the targets latency // period old
        latency = p.action_latency + self._frame_wait()
        switch_at = latency % cfg.substeps
        due = self._history[latency // cfg.substeps, :, self._cols].T
        f_new, delta_new = due[:2], due[2:]
        last_switch = int(switch_at.max())
        every, n = cfg.mocap_every, self.num_envs
        noise = self._rng.standard_normal((cfg.substeps // every, 6, n))
        t_sum, t_max, taut, lift = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        phys = self.physics
        for k in range(cfg.substeps):
            if k <= last_switch:
                switch = switch_at == k
                np.copyto(self._f_ss, f_new, where=switch)
                np.copyto(self._delta_cmd, delta_new, where=switch)
            phys.substep(self._f_ss, self._delta_cmd)
            t_sum += phys.tension
            np.maximum(t_max, phys.tension, out=t_max)
            taut += phys.tension > 0.0
            lift += phys.string_lift
            if (k + 1) % every == 0:
                pose = noisy_pose(self.state.p, self.state.q, p.sigma_pos, p.sigma_rot, noise[k // every])
                self.mocap.push(*pose)
        steps = cfg.substeps
        weight = p.mass * cfg.gravity_m_s2
        return StepStats(t_sum / steps, t_max, taut / steps, lift / (steps * weight))

    def _frame_wait(self) -> NDArray[np.int64]:
        """Substeps each env's command waits for its PPM frame now; then walk the phase one period on."""
        frame = self.cfg.action.ppm_frame_s
        if frame <= 0:
            return np.zeros(self.num_envs, np.int64)
        wait = np.rint(self._frame_phase * frame / self.cfg.substep_s).astype(np.int64)
        jitter = self._rng.uniform(-1.0, 1.0, self.num_envs) * self.cfg.action.send_jitter_s / frame
        self._frame_phase = (self._frame_phase + self._frame_advance + jitter) % 1.0
        return wait

    def action_latency_s(self) -> Array:
        """Each env's action latency for its next command (s): its own plus the PPM-frame wait."""
        frame_wait = np.rint(self._frame_phase * self.cfg.action.ppm_frame_s / self.cfg.substep_s)
        return (self.params.action_latency.astype(np.float64) + frame_wait) * self.cfg.substep_s

    def observe_raw(self) -> Array:
        """The 23 raw observation values ``(N, 23)``: delayed mocap estimates and the current PPM."""
        obs = np.empty((self.num_envs, OBS_DIM))
        obs[:, : PPM.start] = self.mocap.output(self.params.mocap_latency)
        obs[:, PPM] = self.ppm
        return obs

    def hanging_pose(self, offset_xy: Array, rows: NDArray[np.bool_]) -> tuple[Array, Array]:
        """Poses ``p`` (3, n), ``q`` (4, n) of the envs ``rows`` hanging on their taut string (its length,
        static stretch and attachment), the attachment displaced horizontally by ``offset_xy`` (2, n) along
        the sphere, and the body turned so that the CoM hangs on the string's line (at rest relative to it).
        """
        prm, g = self.params, self.cfg.gravity_m_s2
        radius = prm.string_length[rows] + prm.mass[rows] * g / prm.string_k[rows]
        depth = np.sqrt(np.maximum(radius**2 - (offset_xy**2).sum(axis=0), 0.0))
        up = np.stack([-offset_xy[0], -offset_xy[1], depth]) / radius  # attachment -> anchor
        r_att = np.stack([-prm.com_offset[0, rows], -prm.com_offset[1, rows], prm.attach_height[rows]])
        arm = np.linalg.norm(r_att, axis=0)
        # the rotation taking the body vector r_att onto the string direction
        axis = np.cross(r_att, up, axis=0) / arm
        sin = np.linalg.norm(axis, axis=0)
        angle = np.arctan2(sin, np.einsum("in,in->n", r_att, up) / arm)
        q = quat.from_rotation_vector(axis * (angle / np.maximum(sin, 1e-12)))
        attachment = np.asarray(self.cfg.room.anchor_m)[:, None] - radius * up
        return attachment - arm * up, q
