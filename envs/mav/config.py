"""Every parameter of the tethered flapping-wing MAV, as one typed, validated config.

Defaults are those of ``shared/reference/flapping_mav.md`` (DelFly-Nimble-scaled, §2.8). The sim, the rig
emulator and the real rig all build from a :class:`MavConfig`; invalid values raise a pydantic
``ValidationError`` whose message names the field (e.g. ``string.length_m``).

Randomisation spans (:class:`RandomisationConfig`): a field ending in ``_scale`` multiplies the nominal
value, one ending in ``_offset_*`` is added to it, any other span is the absolute range sampled. Each is
``(lo, hi)`` with ``lo <= hi``, sampled uniformly per episode and per env (``beta_scale``: log-uniformly).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, PositiveFloat, model_validator

from envs.mav.envelope import ActionEnvelope

NOMINAL_MASS_KG = 0.02985  # DelFly Nimble with markers; the thrust coefficients c1, c2 scale with mass / this


def _ordered(span: tuple[float, float]) -> tuple[float, float]:
    if not span[0] <= span[1]:
        raise ValueError(f"span must satisfy lo <= hi, got {span}")
    return span


Span = Annotated[tuple[float, float], AfterValidator(_ordered)]
Vec3 = tuple[float, float, float]
NonNeg = Annotated[float, Field(ge=0.0)]


class FrozenConfig(BaseModel):
    """Base of every MAV config: immutable, unknown fields rejected."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class AirframeConfig(FrozenConfig):
    """Rigid body, wings, motors and servos (§2.3-2.5). Body frame: x forward, y left, z up."""

    mass_kg: PositiveFloat = NOMINAL_MASS_KG
    inertia_kg_m2: tuple[PositiveFloat, PositiveFloat, PositiveFloat] = (1.02e-4, 1.00e-4, 3.54e-5)
    com_offset_m: tuple[float, float] = (0.0, 0.0)
    l_z_m: float = 0.027  # aerodynamic centre above the CoM
    l_y_m: PositiveFloat = 0.09  # lateral aerodynamic centre (roll / yaw arm)
    x_ac_m: float = 0.0  # aerodynamic centre ahead of the CoM
    l_w_m: NonNeg = 0.0  # aerodynamic-centre shift per sin(tilt) (Nimble-like pitch: 0.081)
    kappa: Annotated[float, Field(ge=0.0, le=1.0)] = 1.0  # 1: servo tilts the flap plane, 0: pure AC shift
    c1_n_per_hz: PositiveFloat = 0.0107  # thrust per wing T = c1 f + c2 (at the nominal mass)
    c2_n: float = -0.03925
    f_max_hz: PositiveFloat = 24.0
    u_dead: Annotated[float, Field(ge=0.0, lt=1.0)] = 0.05
    k_bat: PositiveFloat = 1.0
    r_sag: Annotated[float, Field(ge=0.0, lt=1.0)] = 0.0
    tau_motor_s: PositiveFloat = 0.08
    servo_omega_rad_s: PositiveFloat = 40.0
    servo_zeta: PositiveFloat = 0.634
    servo_rate_max_rad_s: PositiveFloat = 4.0
    delta_max_deg: PositiveFloat = 18.0
    delta_0_deg: tuple[float, float] = (0.0, 0.0)  # servo neutral offsets, left, right
    beta_n_s_per_m_hz: tuple[NonNeg, NonNeg, NonNeg] = (2.08e-3, 2.0e-4, 1.0e-3)  # per wing
    drag_area_m2: NonNeg = 2e-3  # C_D A of the body
    # body and idle-wing rotational drag, present whether or not the wings flap (the spec is silent;
    # calibrate from the motors-off hanging log, spec §4.3). Small against the flapping damping in flight
    rot_damping_n_m_s: tuple[NonNeg, NonNeg, NonNeg] = (1e-5, 1e-5, 1e-5)
    air_density_kg_m3: PositiveFloat = 1.2
    h_below_m: NonNeg = 0.05  # lowest point below the CoM (floor contact)


class StringConfig(FrozenConfig):
    """The tether: a unilateral spring-damper from the ceiling anchor (§2.6)."""

    length_m: PositiveFloat = 2.9
    stiffness_n_per_m: PositiveFloat = 200.0
    damping_ratio: NonNeg = 0.3
    attach_height_m: float = 0.02  # attachment point above the CoM, body z


class RoomConfig(FrozenConfig):
    """Vicon room geometry (world frame, z up, metres): the anchor and the allowed box."""

    anchor_m: Vec3 = (0.0, 0.0, 3.2)
    box_min_m: Vec3 = (-3.0, -3.0, 0.0)
    box_max_m: Vec3 = (3.0, 3.0, 3.2)
    ceiling_margin_m: NonNeg = 0.15  # terminate above box_max z - this (string near horizontal)
    wall_margin_m: NonNeg = 0.1
    floor_stiffness_n_per_m: NonNeg = 500.0  # contact spring at the lowest point (h_below under the CoM)
    floor_damping_ratio: NonNeg = 1.0

    @model_validator(mode="after")
    def _anchor_inside(self) -> RoomConfig:
        if not all(lo < hi for lo, hi in zip(self.box_min_m, self.box_max_m, strict=True)):
            raise ValueError("box_min_m must be below box_max_m on every axis")
        if not all(
            lo <= a <= hi for lo, a, hi in zip(self.box_min_m, self.anchor_m, self.box_max_m, strict=True)
        ):
            raise ValueError("anchor_m must lie inside the room box")
        return self


class MocapConfig(FrozenConfig):
    """Motion capture: sampling, noise, latency and the rig's estimator (§4)."""

    rate_hz: PositiveFloat = 100.0
    latency_s: NonNeg = 0.01
    sigma_pos_m: NonNeg = 2e-4
    sigma_rot_rad: NonNeg = 0.002
    filter_hz: NonNeg = 0.0  # first-order low-pass cut-off on v, w, a, alpha; 0 = raw backward differences
    angular_frame: Literal["body", "world"] = "body"
    max_latency_s: PositiveFloat = 0.05  # length of the delay line


DIRECT_MIXING = ((1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.0), (0.0, 0.0, 0.0, 1.0))
"""Channels = left motor, right motor, left servo, right servo."""
MIXED_MIXING = ((1.0, 1.0, 0.0, 0.0), (1.0, -1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 1.0), (0.0, 0.0, 1.0, -1.0))
"""Channels = throttle, roll (differential motor), pitch (common servo), yaw (differential servo)."""

Row4 = tuple[float, float, float, float]


class ActionConfig(FrozenConfig):
    """Action cast (report §4.3): ``PPM += step * a`` inside the action envelope; PPM -> actuators by a 4x4
    mixing matrix.

    ``envelope: rig`` (default) is the rig's envelope (:mod:`envs.mav.envelope`): the step is
    ``min(zeta_us, max_rate_us_per_s / control_hz)``, PPM in whole us, no motor reversal without a hold,
    exactly as the rig's safety layer enforces it. ``per_step`` is the cast the MAV policies shipped before
    2026-12-18 were trained with: ``zeta_us`` per step at any rate, clipped, no reversal hold (so 2-10 x the
    slew the rig allows at 10-50 Hz).

    ``mixing`` maps channel deviations from ``centre_us`` to actuator deviations (rows: left motor,
    right motor, left servo, right servo). ``trim_us`` is the initial PPM (wings flapping equally, servos
    centred): with the mixed matrix use e.g. ``(1690, 1500, 1500, 1500)``.
    """

    envelope: Literal["rig", "per_step"] = "rig"
    zeta_us: PositiveFloat = 200.0
    max_rate_us_per_s: PositiveFloat = 1000.0
    ppm_min_us: int = 1100
    ppm_max_us: int = 1900
    centre_us: float = 1500.0
    trim_us: Row4 = (1690.0, 1690.0, 1500.0, 1500.0)
    mixing: tuple[Row4, Row4, Row4, Row4] = DIRECT_MIXING
    latency_s: NonNeg = 0.02
    # The firmware adopts a command at the start of its next PPM frame (22.5 ms), and the control clock and
    # the frame clock drift against each other: each command waits a further 0..ppm_frame_s, a phase drawn
    # per episode that walks by control_period mod ppm_frame_s each step, jittered by send_jitter_s (the
    # laptop's timing). 0 = commands apply at once (the cast before 2026-12-18).
    ppm_frame_s: NonNeg = 0.0225
    send_jitter_s: NonNeg = 0.001

    @model_validator(mode="after")
    def _ranges(self) -> ActionConfig:
        if not self.ppm_min_us < self.centre_us < self.ppm_max_us:
            raise ValueError("need ppm_min_us < centre_us < ppm_max_us")
        if not all(self.ppm_min_us <= t <= self.ppm_max_us for t in self.trim_us):
            raise ValueError(f"trim_us must lie in [{self.ppm_min_us}, {self.ppm_max_us}]")
        if self.envelope == "rig" and not all(float(t).is_integer() for t in self.trim_us):
            raise ValueError(
                "trim_us: the rig envelope moves in whole microseconds, so the trim must be whole"
            )
        return self

    def step_us(self, control_hz: float) -> float:
        """The most a channel moves in one command at ``control_hz`` (an action of 1)."""
        if self.envelope == "per_step":
            return float(self.zeta_us)
        return self.rig_envelope().step_us(1.0 / control_hz)

    def rig_envelope(self) -> ActionEnvelope:
        """The envelope these settings describe (range, slew) with the motor channels of ``mixing``: the
        channels that reach a motor row."""
        motors = tuple(j for j in range(4) if self.mixing[0][j] or self.mixing[1][j])
        return ActionEnvelope(self.ppm_min_us, self.ppm_max_us, self.zeta_us, self.max_rate_us_per_s, motors)


PER_STEP_CAST = {"envelope": "per_step", "ppm_frame_s": 0.0}
"""The ``action`` settings of the cast before 2026-12-18 (200 us per step at any rate, no reversal hold,
commands applied at once): every MAV policy shipped before that date was trained with it."""


class DisturbanceConfig(FrozenConfig):
    """Constant external force (world: drafts) and trim moment (body, at hover thrust; it scales with the
    total thrust, so it vanishes with the wings idle) when randomisation is off."""

    force_n: Vec3 = (0.0, 0.0, 0.0)
    moment_n_m: Vec3 = (0.0, 0.0, 0.0)


class RandomisationConfig(FrozenConfig):
    """Domain-randomisation ranges of §2.8 (see the module docstring for the span semantics)."""

    enabled: bool = True
    mass_scale: Span = (0.9, 1.1)
    inertia_scale: Span = (0.8, 1.2)  # each axis independently
    com_offset_m: Span = (-0.003, 0.003)  # x and y independently
    l_z_m: Span = (0.015, 0.045)
    l_y_m: Span = (0.08, 0.10)
    thrust_scale: Span = (0.9, 1.1)  # per wing, independently
    k_bat: Span = (0.85, 1.02)
    r_sag: Span = (0.0, 0.05)
    motor_gain_scale: Span = (0.95, 1.05)  # per wing
    tau_motor_s: Span = (0.05, 0.12)
    servo_omega_rad_s: Span = (25.0, 60.0)
    servo_zeta: Span = (0.5, 0.9)
    delta_max_scale: Span = (0.85, 1.15)
    delta_0_offset_deg: Span = (-2.0, 2.0)  # per wing
    beta_scale: Span = (0.5, 2.0)  # log-uniform, each axis
    drag_area_scale: Span = (0.5, 2.0)
    rot_damping_scale: Span = (0.5, 2.0)  # each axis
    string_stiffness_n_per_m: Span = (100.0, 400.0)
    string_damping_ratio: Span = (0.1, 0.5)
    string_length_offset_m: Span = (-0.02, 0.02)
    attach_height_offset_m: Span = (-0.01, 0.01)
    disturbance_force_n: Span = (0.0, 0.02)  # magnitude, random direction
    disturbance_moment_n_m: Span = (0.0, 2e-4)
    action_latency_s: Span = (0.0, 0.05)
    mocap_latency_s: Span = (0.005, 0.03)
    sigma_pos_m: Span = (1e-4, 5e-4)
    sigma_rot_rad: Span = (0.001, 0.005)

    @model_validator(mode="after")
    def _positive(self) -> RandomisationConfig:
        must_be_positive: tuple[str, ...]
        must_be_positive = ("mass_scale", "inertia_scale", "l_y_m", "thrust_scale", "k_bat", "tau_motor_s")
        must_be_positive += ("servo_omega_rad_s", "servo_zeta", "delta_max_scale", "beta_scale")
        must_be_positive += ("string_stiffness_n_per_m",)
        for name in must_be_positive:
            if getattr(self, name)[0] <= 0.0:
                raise ValueError(f"{name}: lower bound must be > 0, got {getattr(self, name)}")
        must_be_non_negative: tuple[str, ...]
        must_be_non_negative = ("r_sag", "drag_area_scale", "rot_damping_scale", "string_damping_ratio")
        must_be_non_negative += ("disturbance_force_n",)
        must_be_non_negative += ("disturbance_moment_n_m", "action_latency_s", "mocap_latency_s")
        must_be_non_negative += ("sigma_pos_m", "sigma_rot_rad")
        for name in must_be_non_negative:
            if getattr(self, name)[0] < 0.0:
                raise ValueError(f"{name}: lower bound must be >= 0, got {getattr(self, name)}")
        return self


class MavConfig(FrozenConfig):
    """The whole MAV simulator: timing, gravity and every sub-config."""

    control_hz: PositiveFloat = 5.0
    substep_s: PositiveFloat = 0.002
    gravity_m_s2: PositiveFloat = 9.81
    airframe: AirframeConfig = AirframeConfig()
    string: StringConfig = StringConfig()
    room: RoomConfig = RoomConfig()
    mocap: MocapConfig = MocapConfig()
    action: ActionConfig = ActionConfig()
    disturbance: DisturbanceConfig = DisturbanceConfig()
    randomisation: RandomisationConfig = RandomisationConfig()

    @property
    def ppm_step_us(self) -> float:
        """The most a PPM channel moves in one control period (an action of 1)."""
        return self.action.step_us(self.control_hz)

    @property
    def substeps(self) -> int:
        """Physics substeps per control period."""
        return round(1.0 / (self.control_hz * self.substep_s))

    @property
    def mocap_every(self) -> int:
        """Substeps between two mocap samples."""
        return round(1.0 / (self.mocap.rate_hz * self.substep_s))

    @model_validator(mode="after")
    def _timing(self) -> MavConfig:
        if not math.isclose(self.substeps * self.control_hz * self.substep_s, 1.0, rel_tol=1e-9):
            raise ValueError("control_hz: the control period must be a whole number of substep_s")
        if not math.isclose(self.mocap_every * self.mocap.rate_hz * self.substep_s, 1.0, rel_tol=1e-9):
            raise ValueError("mocap.rate_hz: the mocap period must be a whole number of substep_s")
        if self.substeps % self.mocap_every:
            raise ValueError("mocap.rate_hz: the control period must be a whole number of mocap periods")
        rnd = self.randomisation
        k_max = max(self.string.stiffness_n_per_m, rnd.string_stiffness_n_per_m[1] if rnd.enabled else 0.0)
        m_min = self.airframe.mass_kg * (rnd.mass_scale[0] if rnd.enabled else 1.0)
        if math.sqrt(k_max / m_min) * self.substep_s > 0.5:
            raise ValueError("substep_s: string stiffness needs sqrt(k/m) * substep_s <= 0.5 (spec §3)")
        latency_max = max(self.mocap.latency_s, rnd.mocap_latency_s[1] if rnd.enabled else 0.0)
        if latency_max > self.mocap.max_latency_s:
            raise ValueError("mocap.max_latency_s: shorter than the largest mocap latency")
        return self

    @property
    def max_action_latency_steps(self) -> int:
        """Whole control periods the longest possible action latency spans."""
        rnd = self.randomisation
        latency = max(self.action.latency_s, rnd.action_latency_s[1] if rnd.enabled else 0.0)
        return round((latency + self.action.ppm_frame_s) / self.substep_s) // self.substeps
