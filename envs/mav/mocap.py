"""Motion capture: noisy pose samples and the rig's estimator of the 19 mocap values (spec §4).

The estimator sees only poses (position + quaternion) at the mocap rate, exactly as the rig does, and
derives velocity, angular velocity and both accelerations by backward differences, each optionally
low-passed (first order). Its output goes through a per-env delay line (the mocap latency). The same
:class:`MocapEstimator` runs on a stream of real poses: call :meth:`MocapEstimator.push` per frame.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from envs.mav import quat
from envs.mav.config import MocapConfig
from envs.mav.layout import ACC, ALPHA, MOCAP_DIM, OMEGA, POS, QUAT, VEL

Array = NDArray[np.float64]


def noisy_pose(p: Array, q: Array, sigma_pos: Array, sigma_rot: Array, noise: Array) -> tuple[Array, Array]:
    """Pose samples: position ``(3, N)`` plus ``sigma_pos * noise[:3]``, attitude ``(4, N)`` turned by a
    small random rotation ``sigma_rot * noise[3:]`` (body frame); ``noise`` is standard normal ``(6, N)``."""
    turn = quat.from_rotation_vector(sigma_rot * noise[3:])
    return p + sigma_pos * noise[:3], quat.multiply(q, turn)


class MocapEstimator:
    """Backward-difference estimator of N pose streams at a fixed rate, with a latency delay line.

    ``delay_ticks`` (N,) says how many mocap periods old the reported estimate is.
    """

    def __init__(self, num_envs: int, cfg: MocapConfig) -> None:
        self.cfg = cfg
        self.dt = 1.0 / cfg.rate_hz
        self.body_frame = cfg.angular_frame == "body"
        self.smooth = 1.0 - math.exp(-2.0 * math.pi * cfg.filter_hz * self.dt) if cfg.filter_hz > 0 else 1.0
        self.depth = round(cfg.max_latency_s * cfg.rate_hz) + 1
        self.line = np.zeros((self.depth, MOCAP_DIM, num_envs))  # ring buffer of estimates
        self.head = 0
        self._p = np.zeros((3, num_envs))
        self._q = np.zeros((4, num_envs))
        self._q[3] = 1.0
        self._v = np.zeros((3, num_envs))
        self._w = np.zeros((3, num_envs))
        self._cols = np.arange(num_envs)

    def reset(
        self, rows: NDArray[np.bool_], p: Array, q: Array, v: Array | None = None, w: Array | None = None
    ) -> None:
        """Restart the streams in ``rows`` from pose ``p`` (3, n), ``q`` (4, n) with velocity estimates
        ``v``, ``w`` (3, n; default zero) and zero accelerations; the delay line is filled with it."""
        n = int(rows.sum())
        self._p[:, rows] = p
        self._q[:, rows] = q
        self._v[:, rows] = 0.0 if v is None else v
        self._w[:, rows] = 0.0 if w is None else w
        est = np.zeros((MOCAP_DIM, n))
        est[POS], est[QUAT] = p, quat.canonical(q)
        est[VEL], est[OMEGA] = self._v[:, rows], self._w[:, rows]
        self.line[:, :, rows] = est

    def push(self, p: Array, q: Array) -> None:
        """Feed one pose frame ``p`` (3, N), ``q`` (4, N) of every stream and update the estimates."""
        q = np.where(np.einsum("in,in->n", q, self._q) < 0.0, -q, q)  # continuity with the last frame
        dq = (
            quat.multiply(quat.conjugate(self._q), q)
            if self.body_frame
            else quat.multiply(q, quat.conjugate(self._q))
        )
        k, dt = self.smooth, self.dt
        v = self._v + k * ((p - self._p) / dt - self._v)
        w = self._w + k * (quat.to_rotation_vector(dq) / dt - self._w)
        prev = self.line[self.head]
        self.head = (self.head + 1) % self.depth
        est = self.line[self.head]
        est[POS], est[QUAT], est[VEL], est[OMEGA] = p, quat.canonical(q), v, w
        est[ACC] = prev[ACC] + k * ((v - self._v) / dt - prev[ACC])
        est[ALPHA] = prev[ALPHA] + k * ((w - self._w) / dt - prev[ALPHA])
        self._p, self._q, self._v, self._w = p, q, v, w

    def output(self, delay_ticks: NDArray[np.int64]) -> Array:
        """The estimates ``(N, 19)`` reported ``delay_ticks`` mocap periods after they were computed."""
        slot = (self.head - np.minimum(delay_ticks, self.depth - 1)) % self.depth
        return self.line[slot, :, self._cols]
