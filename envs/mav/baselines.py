"""Reference controllers for the MAV: fixed throttle, uniform random, and a hand-tuned attitude PD.

A fixed-throttle policy drives both motor channels to a constant PPM and holds it (servo channels held
at their trim). :class:`AttitudePD` is a cascaded PD controller (height -> throttle, position -> desired
tilt, tilt -> differential motor (roll) and common servo (pitch)) that answers "can this rate hold free
flight at all?". Each has ``act(obs) -> actions`` on batches of normalised observations, as a policy has;
``deploy/studies/mav_baselines.py`` scores them.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from envs.mav import quat
from envs.mav.config import MavConfig
from envs.mav.layout import OMEGA, POS, PPM, QUAT, VEL
from envs.mav.normalise import ObservationNormaliser


class ThrottleHold:
    """Moves the motor PPM toward ``throttle_us`` as fast as the action cast allows, then holds it."""

    def __init__(self, throttle_us: float, config: MavConfig | None = None) -> None:
        cfg = config or MavConfig()
        self.target = np.array([throttle_us, throttle_us, *cfg.action.trim_us[2:]])
        self.step_us = cfg.ppm_step_us

    def act(self, obs: NDArray[np.floating]) -> NDArray[np.float32]:
        """Actions for normalised observations (PPM at ``(obs - 1500) / 400``)."""
        ppm = 1500.0 + 400.0 * np.asarray(obs)[:, PPM]
        return np.clip((self.target - ppm) / self.step_us, -1.0, 1.0).astype(np.float32)


class UniformRandom:
    """Uniform actions in ``[-1, 1]^act_dim`` (the MAV's 4 by default) from a seeded generator."""

    def __init__(self, seed: int, act_dim: int = 4) -> None:
        self.rng = np.random.default_rng(seed)
        self.act_dim = act_dim

    def act(self, obs: NDArray[np.floating]) -> NDArray[np.float32]:
        """One random action per observation row."""
        return self.rng.uniform(-1.0, 1.0, (len(obs), self.act_dim)).astype(np.float32)


class AttitudePD:
    """Cascaded PD on the observed pose; gains in us per rad (and rad/s), tuned on the nominal MAV at 50 Hz.

    Channel conventions (direct mixing): ch1 - ch2 rolls (more left thrust rolls body z toward -y), the
    common servo ch3 + ch4 pitches (body z toward body +x); pitch is the unstable hover axis.
    """

    def __init__(self, z_ref_m: float, config: MavConfig | None = None) -> None:
        self.cfg = config or MavConfig()
        self.norm = ObservationNormaliser(self.cfg)
        self.z_ref, self.hover_us, self.step_us = z_ref_m, self.cfg.action.trim_us[0], self.cfg.ppm_step_us
        self.kz, self.kvz, self.kxy, self.kvxy, self.tilt_max = 45.0, 60.0, 0.15, 0.25, 0.3
        self.kp_roll, self.kd_roll, self.kp_pitch, self.kd_pitch = 40.0, 12.0, 400.0, 110.0

    def act(self, obs: NDArray[np.floating]) -> NDArray[np.float32]:
        """Actions for normalised observations: move each PPM channel toward the PD's target."""
        raw = self.norm.raw(obs)
        p, v, w, ppm = raw[:, POS], raw[:, VEL], raw[:, OMEGA], raw[:, PPM]
        rot = quat.rotation_matrix(raw[:, QUAT].T).transpose(2, 0, 1)  # (N, 3, 3) body -> world
        body_z = rot[:, :, 2]
        anchor_xy = np.asarray(self.cfg.room.anchor_m[:2])
        tilt = -self.kxy * (p[:, :2] - anchor_xy) - self.kvxy * v[:, :2]  # desired body z, horizontal part
        tilt *= np.minimum(1.0, self.tilt_max / np.maximum(np.linalg.norm(tilt, axis=1, keepdims=True), 1e-9))
        want = np.concatenate([tilt, np.ones((len(raw), 1))], axis=1)
        want /= np.linalg.norm(want, axis=1, keepdims=True)
        err = np.einsum("nji,nj->ni", rot, np.cross(body_z, want))  # rotation body z -> wanted, body frame
        roll = self.kp_roll * err[:, 0] - self.kd_roll * w[:, 0]
        pitch = self.kp_pitch * err[:, 1] - self.kd_pitch * w[:, 1]
        throttle = self.hover_us + self.kz * (self.z_ref - p[:, 2]) - self.kvz * v[:, 2]
        throttle /= np.maximum(body_z[:, 2], 0.5)
        target = np.stack([throttle + roll, throttle - roll, 1500.0 + pitch, 1500.0 + pitch], axis=1)
        return np.clip((target - ppm) / self.step_us, -1.0, 1.0).astype(np.float32)
