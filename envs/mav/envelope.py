"""The action envelope: what one PPM command may do, given the previous one and the time since it.

One definition for the sim and the rig: the sim's PPM cast (:class:`envs.mav.ppm.PpmCast`) and the rig's
safety layer (``hardware_actor.safety``) both call :meth:`ActionEnvelope.limit`, so a policy trained at any
control rate is trained inside exactly the envelope the rig enforces. The rules, per command:

- every channel stays in ``ppm_min_us..ppm_max_us``;
- a channel moves at most ``min(max_step_us, max_rate_us_per_s * dt)``: a rate in us/s (200 us per step at
  5 Hz is 1000 us/s), capped per command;
- a motor channel never reverses without holding one command first (no full -> zero -> full, the swing
  that broke a gearbox in the MAV report);
- the PPM moves in whole microseconds (the serial frame carries integers), truncated toward the previous
  value, which keeps every step inside its window.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ActionEnvelope:
    """Range, slew (per command and per second) and the motor-reversal hold of the PPM channels."""

    ppm_min_us: int = 1100
    ppm_max_us: int = 1900
    max_step_us: float = 200.0
    max_rate_us_per_s: float = 1000.0
    motor_channels: tuple[int, ...] = (0, 1)

    def __post_init__(self) -> None:
        if not self.ppm_min_us < self.ppm_max_us:
            raise ValueError(f"ppm_min_us {self.ppm_min_us} must be below ppm_max_us {self.ppm_max_us}")
        if not (self.max_step_us > 0 and self.max_rate_us_per_s > 0):
            raise ValueError("max_step_us and max_rate_us_per_s must be positive")
        if not all(0 <= c < 4 for c in self.motor_channels):
            raise ValueError(f"motor_channels {self.motor_channels} must name channels 0..3")

    def step_us(self, dt_s: float) -> float:
        """The most a channel may move in one command ``dt_s`` seconds after the last one."""
        return min(self.max_step_us, self.max_rate_us_per_s * max(dt_s, 0.0))

    def limit(self, prev: Array, prev_delta: Array, target: Array, dt_s: float) -> Array:
        """The whole-us PPM nearest ``target`` reachable from ``prev`` (whole us, in range) in one command
        ``dt_s`` after the last, whose change was ``prev_delta``. Arrays are ``(..., 4)``."""
        prev, prev_delta = np.asarray(prev, np.float64), np.asarray(prev_delta, np.float64)
        slew = self.step_us(dt_s)
        lo = np.maximum(-slew, self.ppm_min_us - prev)
        hi = np.minimum(slew, self.ppm_max_us - prev)
        m = list(self.motor_channels)
        rising, falling = prev_delta[..., m] > 0.0, prev_delta[..., m] < 0.0
        lo[..., m] = np.where(rising, np.maximum(lo[..., m], 0.0), lo[..., m])  # hold before going down
        hi[..., m] = np.where(falling, np.minimum(hi[..., m], 0.0), hi[..., m])  # hold before going up
        return prev + np.trunc(np.clip(np.asarray(target, np.float64) - prev, lo, hi))
