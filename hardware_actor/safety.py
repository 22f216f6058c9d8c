"""The safety layer between the policy's PPM target and the serial port.

Rules (README, "Safety"): every channel stays in 1100..1900 us; a channel moves at most
``min(zeta, max_rate * dt)`` per step; on the motor channels the per-step change itself changes by at most
``motor_jerk`` (so a motor that was speeding up must pass through a hold before slowing down: no
full -> zero -> full bang-bang that breaks gearboxes). A non-finite target or state, stale mocap, a
geofence breach, too much tilt or an e-stop trips the layer: it commands idle (motors 1100, servos
neutral, the firmware's failsafe pose) and stays there until ``reset``. Every intervention is counted.
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from envs.mav import quat

log = logging.getLogger(__name__)
PPM = tuple[int, int, int, int]


@dataclass(frozen=True)
class Hemisphere:
    """The string's reach: stay closer than ``radius - margin`` to the anchor."""

    anchor: tuple[float, float, float]
    radius: float

    def violated(self, pos: NDArray[np.float64], margin: float) -> bool:
        """True when ``pos`` is within ``margin`` of (or past) the sphere."""
        return float(np.linalg.norm(pos - np.asarray(self.anchor))) >= self.radius - margin


@dataclass(frozen=True)
class Cylinder:
    """A vertical cylinder about the anchor's axis, between ``z_min`` and ``z_max``."""

    axis_xy: tuple[float, float]
    radius: float
    z_min: float
    z_max: float

    def violated(self, pos: NDArray[np.float64], margin: float) -> bool:
        """True when ``pos`` is within ``margin`` of (or outside) the cylinder's wall, floor or lid."""
        r = math.hypot(pos[0] - self.axis_xy[0], pos[1] - self.axis_xy[1])
        return r >= self.radius - margin or not self.z_min + margin <= pos[2] <= self.z_max - margin


@dataclass(frozen=True)
class Cone:
    """A downward cone: apex (e.g. the anchor), vertical axis, ``half_angle`` in radians."""

    apex: tuple[float, float, float]
    half_angle: float

    def violated(self, pos: NDArray[np.float64], margin: float) -> bool:
        """True when ``pos`` is above the apex or within ``margin`` of the cone's surface."""
        depth = self.apex[2] - pos[2]
        r = math.hypot(pos[0] - self.apex[0], pos[1] - self.apex[1])
        return depth <= 0 or r >= depth * math.tan(self.half_angle) - margin


Fence = Hemisphere | Cylinder | Cone


@dataclass(frozen=True)
class SafetyLimits:
    """Limits of the safety layer; ``neutral`` is the idle/failsafe PPM (motors 1100, servos 1500)."""

    ppm_min: int = 1100
    ppm_max: int = 1900
    zeta_us: float = 200.0
    max_rate_us_per_s: float = 1000.0
    motor_jerk_us: float = 200.0
    motor_channels: tuple[int, ...] = (0, 1)
    neutral: PPM = (1100, 1100, 1500, 1500)
    stale_s: float = 0.1
    tilt_max_rad: float | None = math.radians(80.0)
    fences: tuple[Fence, ...] = ()
    fence_margin_m: float = 0.05

    def __post_init__(self) -> None:
        if self.motor_jerk_us < self.zeta_us:
            raise ValueError("motor_jerk_us must be >= zeta_us so every limit can hold at once")
        if not all(self.ppm_min <= v <= self.ppm_max for v in self.neutral):
            raise ValueError(f"neutral {self.neutral} outside {self.ppm_min}..{self.ppm_max}")


@dataclass(frozen=True)
class SafetyVerdict:
    """What the layer lets through: ``ppm`` to send, ``ok`` False once tripped, with the ``reason``."""

    ok: bool
    ppm: PPM
    reason: str | None = None


def tilt_rad(quat_xyzw: NDArray[np.float64]) -> float:
    """Angle between the body z axis and world z for a (not necessarily unit) quaternion x, y, z, w: the
    sim goals' ``max_tilt_deg`` uses the same :func:`envs.mav.quat.tilt_rad`."""
    return float(quat.tilt_rad(np.asarray(quat_xyzw, np.float64)[:, None])[0])


def state_fault(state: NDArray[np.float64], age_s: float, limits: SafetyLimits) -> str | None:
    """The reason the 19-value mocap ``state`` (``age_s`` old) is unsafe to fly on, or None."""
    if not np.all(np.isfinite(state)) or not math.isfinite(age_s):
        return "nan_state"
    if age_s > limits.stale_s:
        return "stale_mocap"
    pos = state[:3]
    if any(f.violated(pos, limits.fence_margin_m) for f in limits.fences):
        return "geofence"
    if limits.tilt_max_rad is not None and tilt_rad(state[3:7]) > limits.tilt_max_rad:
        return "tilt"
    return None


def limit_step(
    prev: NDArray[np.float64], prev_delta: NDArray[np.float64], target: NDArray[np.float64], dt: float,
    limits: SafetyLimits,
) -> NDArray[np.float64]:  # fmt: skip
    """The whole-us PPM nearest ``target`` reachable from ``prev`` in one step of ``dt`` s under the limits.

    The step is truncated toward zero, which keeps it inside every window (each contains 0).
    """
    slew = min(limits.zeta_us, limits.max_rate_us_per_s * max(dt, 0.0))
    lo = np.maximum(-slew, limits.ppm_min - prev)
    hi = np.minimum(slew, limits.ppm_max - prev)
    motors = list(limits.motor_channels)
    lo[motors] = np.maximum(lo[motors], prev_delta[motors] - limits.motor_jerk_us)
    hi[motors] = np.minimum(hi[motors], prev_delta[motors] + limits.motor_jerk_us)
    return prev + np.trunc(np.clip(target - prev, lo, hi))


@dataclass
class SafetyLayer:
    """Stateful wrapper over the pure rules: remembers the last PPM and change, latches trips, counts."""

    limits: SafetyLimits = field(default_factory=SafetyLimits)
    interventions: Counter[str] = field(default_factory=Counter)
    tripped: str | None = None
    _ppm: NDArray[np.float64] = field(init=False, repr=False)
    _delta: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.reset()

    @property
    def ppm(self) -> PPM:
        """The PPM last let through."""
        return _as_ppm(self._ppm)

    def reset(self) -> None:
        """Re-arm from idle (motors 1100, servos neutral) with no motion history; clears a trip."""
        self._ppm = np.asarray(self.limits.neutral, np.float64)
        self._delta = np.zeros(4)
        self.tripped = None

    def trip(self, reason: str) -> SafetyVerdict:
        """Command idle now and latch ``reason`` until ``reset``."""
        if self.tripped is None:
            self.tripped = reason
            self.interventions[f"trip:{reason}"] += 1
            log.warning("safety trip: %s -> idle", reason)
        self._ppm = np.asarray(self.limits.neutral, np.float64)
        self._delta = np.zeros(4)
        return SafetyVerdict(False, self.ppm, self.tripped)

    def filter(
        self, target: NDArray[np.float64], state: NDArray[np.float64], age_s: float, dt: float,
        estop: bool = False,
    ) -> SafetyVerdict:  # fmt: skip
        """Turn the policy's PPM ``target`` into the PPM to send now, given the mocap ``state``."""
        if self.tripped is not None:
            return self.trip(self.tripped)
        reason = "estop" if estop else state_fault(state, age_s, self.limits)
        target = np.asarray(target, np.float64)
        if reason is None and (target.shape != (4,) or not np.all(np.isfinite(target))):
            reason = "nan_action"
        if reason is not None:
            return self.trip(reason)
        new = limit_step(self._ppm, self._delta, target, dt, self.limits)
        if np.any(new != np.rint(target)):
            self.interventions["limited"] += 1
        self._delta, self._ppm = new - self._ppm, new
        return SafetyVerdict(True, self.ppm)


def _as_ppm(values: NDArray[np.float64]) -> PPM:
    a, b, c, d = (int(v) for v in values)
    return (a, b, c, d)
