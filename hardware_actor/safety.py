"""The safety layer between the policy's PPM target and the serial port.

Every command goes through the action envelope the sim trains in (:class:`envs.mav.envelope.ActionEnvelope`:
range, slew in us/s capped per command, no motor reversal without a hold), with ``dt`` the time since the
last command. A non-finite target or state, stale mocap, a quaternion that is not a unit one, a geofence
breach, too much tilt, or an outside fault (e-stop, the serial link's guard) trips the layer: it commands
idle (motors 1100, servos neutral: the firmware's failsafe pose) and stays there until ``reset``. Every
check is written so that a NaN trips it. Every intervention is counted.
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from envs.mav import quat
from envs.mav.envelope import ActionEnvelope

log = logging.getLogger(__name__)
PPM = tuple[int, int, int, int]


@dataclass(frozen=True)
class Hemisphere:
    """The string's reach: stay closer than ``radius - margin`` to the anchor."""

    anchor: tuple[float, float, float]
    radius: float

    def violated(self, pos: NDArray[np.float64], margin: float) -> bool:
        """True unless ``pos`` is more than ``margin`` inside the sphere (a NaN is outside)."""
        return not float(np.linalg.norm(pos - np.asarray(self.anchor))) < self.radius - margin


@dataclass(frozen=True)
class Cylinder:
    """A vertical cylinder about the anchor's axis, between ``z_min`` and ``z_max``."""

    axis_xy: tuple[float, float]
    radius: float
    z_min: float
    z_max: float

    def violated(self, pos: NDArray[np.float64], margin: float) -> bool:
        """True unless ``pos`` is more than ``margin`` inside the wall and within ``margin`` of neither
        floor nor lid (a NaN is outside)."""
        r = math.hypot(pos[0] - self.axis_xy[0], pos[1] - self.axis_xy[1])
        return not (r < self.radius - margin and self.z_min + margin <= pos[2] <= self.z_max - margin)


@dataclass(frozen=True)
class Cone:
    """A downward cone: apex (e.g. the anchor), vertical axis, ``half_angle`` in radians."""

    apex: tuple[float, float, float]
    half_angle: float

    def violated(self, pos: NDArray[np.float64], margin: float) -> bool:
        """True unless ``pos`` is below the apex and more than ``margin`` inside the cone's surface (a NaN
        is outside)."""
        depth = self.apex[2] - pos[2]
        r = math.hypot(pos[0] - self.apex[0], pos[1] - self.apex[1])
        return not (depth > 0 and r < depth * math.tan(self.half_angle) - margin)


Fence = Hemisphere | Cylinder | Cone


@dataclass(frozen=True)
class SafetyLimits:
    """Limits of the safety layer: the action ``envelope`` (the rig's, shared with the sim); ``neutral`` is
    the idle/failsafe PPM (motors 1100, servos 1500); ``jitter_s`` how early on its period a command may
    come and still get the whole period's slew (the sim's step, exactly); ``quat_norm_tol`` how far the
    mocap quaternion's norm may be from 1."""

    envelope: ActionEnvelope = field(default_factory=ActionEnvelope)
    neutral: PPM = (1100, 1100, 1500, 1500)
    jitter_s: float = 0.005  # a command at most this much early on its period counts as on time
    stale_s: float = 0.1
    quat_norm_tol: float = 0.05
    tilt_max_rad: float | None = math.radians(80.0)
    fences: tuple[Fence, ...] = ()
    fence_margin_m: float = 0.05

    def __post_init__(self) -> None:
        lo, hi = self.envelope.ppm_min_us, self.envelope.ppm_max_us
        if not all(lo <= v <= hi for v in self.neutral):
            raise ValueError(f"neutral {self.neutral} outside {lo}..{hi}")


def command_dt(elapsed_s: float, period_s: float, limits: SafetyLimits) -> float:
    """The ``dt`` the envelope gets for a command ``elapsed_s`` after the last one on a ``period_s`` clock:
    the elapsed time, except that a command at most ``limits.jitter_s`` early counts as one period."""
    return max(elapsed_s, period_s) if elapsed_s >= period_s - limits.jitter_s else elapsed_s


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
    """The reason the 19-value mocap ``state`` (``age_s`` old) is unsafe to fly on, or None. Every test is
    "not (safe)", so a NaN anywhere trips it."""
    state = np.asarray(state, np.float64)
    if state.shape != (19,) or not (np.all(np.isfinite(state)) and math.isfinite(age_s)):
        return "nan_state"
    if not age_s <= limits.stale_s:
        return "stale_mocap"
    with np.errstate(over="ignore"):  # an overflowing norm is inf: it trips like any other bad norm
        norm = float(np.linalg.norm(state[3:7]))
    if not abs(norm - 1.0) <= limits.quat_norm_tol:
        return "bad_quaternion"
    pos = state[:3]
    if any(f.violated(pos, limits.fence_margin_m) for f in limits.fences):
        return "geofence"
    if limits.tilt_max_rad is not None and not tilt_rad(state[3:7]) <= limits.tilt_max_rad:
        return "tilt"
    return None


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
        return SafetyVerdict(False, self.ppm, self.tripped)

    def filter(
        self, target: NDArray[np.float64], state: NDArray[np.float64], age_s: float, dt: float,
        fault: str | None = None,
    ) -> SafetyVerdict:  # fmt: skip
        """Turn the policy's PPM ``target`` into the PPM to send now, ``dt`` s after the last command,
        given the mocap ``state``; an outside ``fault`` (e-stop, the link's guard) trips it."""
        if self.tripped is not None:
            return self.trip(self.tripped)
        reason = fault or state_fault(state, age_s, self.limits)
        target = np.asarray(target, np.float64)
        if reason is None and (target.shape != (4,) or not np.all(np.isfinite(target))):
            reason = "nan_action"
        if reason is not None:
            return self.trip(reason)
        new = self.limits.envelope.limit(self._ppm, self._delta, target, dt)
        if np.any(new != np.rint(target)):
            self.interventions["limited"] += 1
        self._delta, self._ppm = new - self._ppm, new
        return SafetyVerdict(True, self.ppm)


def _as_ppm(values: NDArray[np.float64]) -> PPM:
    a, b, c, d = (int(v) for v in values)
    return (a, b, c, d)
