"""Typed, validated configuration of the ship tasks (pydantic; invalid values raise naming the field)."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from envs.ship.container import N_MAX_RPM

Range = tuple[float, float]
LayoutKind = Literal["channel", "piers", "random"]


class _Config(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def _ordered(value: Range, info: object) -> Range:
    """Reject a ``(low, high)`` pair with ``low > high``."""
    if value[0] > value[1]:
        raise ValueError(f"{getattr(info, 'field_name', 'range')} must be (low, high) with low <= high")
    return value


class StartConfig(_Config):
    """Region the ship starts in (path planning; obstacle layouts place the ship themselves)."""

    x_m: Range = (-2000.0, 2000.0)
    y_m: Range = (-2000.0, 2000.0)
    heading_deg: Range = (-180.0, 180.0)
    speed_mps: Range = Field((4.0, 9.0), description="surge speed at the start, > 0")

    _check_ranges = field_validator("x_m", "y_m", "heading_deg", "speed_mps")(_ordered)

    @field_validator("speed_mps")
    @classmethod
    def _positive_speed(cls, value: Range) -> Range:
        if value[0] <= 0:
            raise ValueError("speed_mps must be > 0 (the model needs U > 0)")
        return value


class ShipConfig(_Config):
    """Control, integration, start region, map and observation scales common to every ship task."""

    control_period_s: float = Field(1.0, gt=0)
    substep_s: float = Field(0.1, gt=0)
    integrator: Literal["rk4", "euler"] = "rk4"
    control_shaft: bool = Field(False, description="add a second action, the shaft command")
    shaft_rpm: float = Field(70.0, gt=0, le=N_MAX_RPM, description="shaft command when not controlled")
    shaft_range_rpm: Range = (20.0, N_MAX_RPM)
    map_half_size_m: float = Field(5000.0, gt=0, description="leaving |x| or |y| <= this terminates")
    leave_map_penalty: float = Field(10.0, ge=0)
    position_scale_m: float = Field(1000.0, gt=0)
    speed_scale_mps: float = Field(7.0, gt=0)
    start: StartConfig = StartConfig()

    _check_shaft_range = field_validator("shaft_range_rpm")(_ordered)

    @field_validator("shaft_range_rpm")
    @classmethod
    def _shaft_limits(cls, value: Range) -> Range:
        if value[0] <= 0 or value[1] > N_MAX_RPM:
            raise ValueError(f"shaft_range_rpm must lie in (0, {N_MAX_RPM}]")
        return value

    @model_validator(mode="after")
    def _whole_substeps(self) -> ShipConfig:
        ratio = self.control_period_s / self.substep_s  # inf for e.g. 1e300 / 1e-300: no whole multiple
        if not np.isfinite(ratio) or abs(ratio - round(ratio)) > 1e-9:
            raise ValueError("control_period_s must be a whole multiple of substep_s")
        return self

    @property
    def substeps(self) -> int:
        """Integrator steps per control period."""
        return round(self.control_period_s / self.substep_s)


class GoalConfig(_Config):
    """Goal reward: the thesis' multivariate Gaussian (peak 1) or boundary reward, plus the -d-dot term;
    docking ends the episode on reaching the berth, with a bonus (else the quay behind it costs a contact)."""

    reward: Literal["gaussian", "boundary"] = "gaussian"
    covariance_m2: tuple[Range, Range] = ((500.0**2, 0.0), (0.0, 500.0**2))
    boundary_radius_m: float = Field(100.0, gt=0)
    direction_weight: float = Field(0.5, ge=0, description="reward -= weight * d_dot / speed_scale")
    success_radius_m: float = Field(100.0, gt=0)
    terminate_on_success: bool = Field(False, description="end the episode within success_radius_m")
    success_bonus: float = Field(0.0, ge=0, description="added to the goal reward within success_radius_m")
    target_distance_m: Range = Field((500.0, 3000.0), description="random target distance from start")

    _check_distance = field_validator("target_distance_m")(_ordered)

    @field_validator("covariance_m2")
    @classmethod
    def _spd(cls, value: tuple[Range, Range]) -> tuple[Range, Range]:
        cov = np.array(value)
        if not np.allclose(cov, cov.T) or np.any(np.linalg.eigvalsh(cov) <= 0):
            raise ValueError("covariance_m2 must be symmetric positive definite")
        return value


class SensorConfig(_Config):
    """One range sensor: mounting point on the hull (body frame, m) and ray direction (deg from the bow)."""

    name: str
    x_m: float
    y_m: float
    angle_deg: float


DEFAULT_SENSORS = (
    SensorConfig(name="front", x_m=87.5, y_m=0.0, angle_deg=0.0),
    SensorConfig(name="back", x_m=-87.5, y_m=0.0, angle_deg=180.0),
    SensorConfig(name="left", x_m=0.0, y_m=-12.7, angle_deg=-90.0),
    SensorConfig(name="right", x_m=0.0, y_m=12.7, angle_deg=90.0),
)


class ObstacleConfig(_Config):
    """Dock segments, range sensors, the Gaussian-style sensor penalty and contact."""

    sensors: tuple[SensorConfig, ...] = DEFAULT_SENSORS
    range_m: float = Field(500.0, gt=0)
    sigma_m: float = Field(100.0, gt=0, description="penalty per sensor = -exp(-(d/sigma)^2 / 2)")
    contact_margin_m: float = Field(5.0, ge=0)
    contact_penalty: float = Field(10.0, ge=0)
    layouts: tuple[LayoutKind, ...] = ("channel", "piers", "random")
    random_segments: int = Field(8, ge=1, le=64)

    @field_validator("sensors", "layouts")
    @classmethod
    def _not_empty(cls, value: tuple[object, ...], info: object) -> tuple[object, ...]:
        if not value:
            raise ValueError(f"{getattr(info, 'field_name', 'value')} must not be empty")
        return value


class ShipTaskConfig(_Config):
    """A ship task: the common ship part, an optional goal, optional obstacles and objective weights.

    ``weights`` maps an objective name (see ``ShipTask.objective_names``) to its weight (default 1).
    """

    ship: ShipConfig = ShipConfig()
    goal: GoalConfig | None = None
    obstacles: ObstacleConfig | None = None
    weights: dict[str, float] = {}

    @model_validator(mode="after")
    def _something_to_do(self) -> ShipTaskConfig:
        if self.goal is None and self.obstacles is None:
            raise ValueError("a ship task needs goal and/or obstacles")
        return self
