"""Action -> PPM cast and PPM -> actuator mapping (report §4.3, spec §2.3), shared by sim and rig.

``PPM_k = limit(PPM_{k-1} + step * a_k)`` with ``a_k`` in ``[-1, 1]^4``, where ``step`` is the most a
channel may move in one control period and ``limit`` the action envelope (:mod:`envs.mav.envelope`, also
the rig's safety layer's); the four channels reach the two motors and two servos through the configured
4x4 mixing matrix. ``ActionConfig.envelope: per_step`` is the older cast: ``clip(PPM + zeta * a)``.
"""

from __future__ import annotations

from typing import cast

import numpy as np
from numpy.typing import NDArray

from envs.mav.config import ActionConfig

Array = NDArray[np.float64]


class PpmCast:
    """The PPM integrator inside the action envelope and the channel mixing of one :class:`ActionConfig`,
    at ``control_hz`` commands per second."""

    def __init__(self, cfg: ActionConfig, control_hz: float) -> None:
        self.cfg = cfg
        self.dt = 1.0 / control_hz
        self.envelope = cfg.rig_envelope() if cfg.envelope == "rig" else None
        self.step_us = cfg.step_us(control_hz)
        self.lo = float(cfg.ppm_min_us)
        self.hi = float(cfg.ppm_max_us)
        self.centre = float(cfg.centre_us)
        self.trim = np.asarray(cfg.trim_us, dtype=np.float64)
        self.mixing = np.asarray(cfg.mixing, dtype=np.float64)

    def target(self, ppm: Array, action: Array) -> Array:
        """The PPM ``(N, 4)`` the action asks for: ``ppm + step_us * a`` (before the envelope's limits).

        Raises ``ValueError`` on a non-finite action; actions outside ``[-1, 1]`` are clipped.
        """
        a = np.asarray(action, dtype=np.float64)
        if not np.all(np.isfinite(a)):
            raise ValueError("action contains a non-finite value")
        return ppm + self.step_us * np.clip(a, -1.0, 1.0)

    def step(self, ppm: Array, delta: Array, action: Array) -> Array:
        """The next PPM ``(N, 4)`` from the current one, its last change ``delta`` and an action:
        ``|dPPM| <= step_us``, in range, and (rig envelope) whole us with the motor-reversal hold."""
        target = self.target(ppm, action)
        if self.envelope is None:
            return np.clip(target, self.lo, self.hi)
        return self.envelope.limit(ppm, delta, target, self.dt)

    def actuators_us(self, ppm: Array) -> Array:
        """Actuator pulse widths ``(N, 4)`` (left motor, right motor, left servo, right servo)."""
        return np.clip(self.centre + (ppm - self.centre) @ self.mixing.T, self.lo, self.hi)

    def motor_fraction(self, actuators_us: Array) -> Array:
        """Motor commands ``u`` in ``[0, 1]`` ``(N, 2)``; ``ppm_min`` is off."""
        return (actuators_us[:, :2] - self.lo) / (self.hi - self.lo)

    def servo_fraction(self, actuators_us: Array) -> Array:
        """Servo commands in ``[-1, 1]`` ``(N, 2)``; ``centre_us`` is neutral."""
        return (actuators_us[:, 2:] - self.centre) / (0.5 * (self.hi - self.lo))

    def channels_for_motor_fraction(self, u: float) -> Array:
        """The PPM ``(4,)`` that puts both motors at fraction ``u`` with the servos neutral (trim helper)."""
        target = np.array([self.lo + u * (self.hi - self.lo)] * 2 + [self.centre] * 2, np.float64)
        # numpy's stubs type solve() of float64 arrays as floating[Any]
        return self.centre + cast(Array, np.linalg.solve(self.mixing, target - self.centre))
