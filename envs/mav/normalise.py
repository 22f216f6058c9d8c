"""Observation normaliser: raw rig units <-> the scaled view the networks see.

Position is taken relative to the anchor and divided by the string length; the quaternion is kept;
velocities, rates and accelerations are divided by fixed typical magnitudes; PPM maps 1100..1900 to
-1..1. The normalised view is clipped to ``+-clip`` so a glitching mocap frame cannot blow up a network.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from envs.mav.config import MavConfig
from envs.mav.layout import ACC, ALPHA, OBS_DIM, OMEGA, POS, PPM, VEL

SCALES = {"vel": 2.0, "omega": 10.0, "acc": 10.0, "alpha": 100.0}  # m/s, rad/s, m/s^2, rad/s^2


class ObservationNormaliser:
    """Affine map ``norm = (raw - offset) / scale`` per observation entry, for one :class:`MavConfig`."""

    def __init__(self, cfg: MavConfig, clip: float = 10.0) -> None:
        self.clip = clip
        self.offset = np.zeros(OBS_DIM)
        self.scale = np.ones(OBS_DIM)
        self.offset[POS] = cfg.room.anchor_m
        self.scale[POS] = cfg.string.length_m
        for sl, key in ((VEL, "vel"), (OMEGA, "omega"), (ACC, "acc"), (ALPHA, "alpha")):
            self.scale[sl] = SCALES[key]
        a = cfg.action
        self.offset[PPM] = 0.5 * (a.ppm_min_us + a.ppm_max_us)
        self.scale[PPM] = 0.5 * (a.ppm_max_us - a.ppm_min_us)

    def normalise(self, raw: NDArray[np.float64]) -> NDArray[np.float32]:
        """Normalised, clipped float32 view of raw observations ``(..., 23)``."""
        return np.clip((raw - self.offset) / self.scale, -self.clip, self.clip).astype(np.float32)

    def raw(self, normalised: NDArray[np.floating]) -> NDArray[np.float64]:
        """Raw values back from a (non-clipped) normalised view."""
        return np.asarray(normalised, dtype=np.float64) * self.scale + self.offset
