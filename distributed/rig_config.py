"""Typed settings of the rig actor (the hardware actor on the rig laptop, or on the emulator)."""

from __future__ import annotations

import math
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from actors.noise import NoiseConfig
from envs.documents import format_validation_error
from envs.mav.config import MavConfig
from hardware_actor.emulator.rig import emulator_config
from hardware_actor.safety import SafetyLimits
from hardware_actor.serial_link import TELEMETRY_TIMEOUT_S
from hardware_actor.session import AUTO_RESET_ON_EMULATOR


def check_single_frame(task_name: str, env_kwargs: dict[str, Any]) -> None:
    """Raise ``ValueError`` if the task's env stacks frames: the rig observes one frame at a time, so a
    policy trained on a stack does not fit the rig's observation."""
    stack = env_kwargs.get("frame_stack", 1)
    if stack != 1:
        raise ValueError(
            f"task {task_name!r}: env.kwargs.frame_stack={stack}, but the rig observes one frame at a time,"
            " so the policy it would fly does not fit the rig's observation"
        )


def tilt_envelope_gap(task_name: str, env_kwargs: dict[str, Any]) -> str | None:
    """Why the task's sim lets the MAV tilt further than the rig's safety layer does, or None.

    A sim goal without ``max_tilt_deg`` (or with a larger one) rewards states past the tilt at which the rig
    ends an episode; a policy trained there may flip the MAV and fail on the rig."""
    limit = SafetyLimits().tilt_max_rad
    if limit is None:
        return None
    rig_deg = math.degrees(limit)
    sim_deg = (env_kwargs.get("goal") or {}).get("max_tilt_deg")
    if sim_deg is not None and sim_deg <= rig_deg:
        return None
    sim = "none" if sim_deg is None else f"{sim_deg:g} deg"
    return (
        f"task {task_name!r}: the sim's tilt limit is {sim}, the rig's safety layer's {rig_deg:g} deg; "
        f"set env.kwargs.goal.max_tilt_deg={rig_deg:g} so that the sim actors do not learn states the rig "
        "never continues from"
    )


class RigConfig(BaseModel):
    """One real MAV flying for one task. Paths and ports are on the machine that offers ``rig: 1``."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    enabled: bool = True
    task: str | None = Field(None, description="task name it serves; None = the run's first task")
    actor_id: str = Field("rig0", pattern=r"^[A-Za-z0-9_.-]+$", description="also the spool's key prefix")
    serial_port: str = Field("/dev/ttyACM0", description="the Arduino (any pyserial URL)")
    mocap: Literal["udp", "ros"] = Field(
        "udp", description="udp: the mocap streams datagrams itself; ros: hardware_actor.ros_bridge.node does"
    )
    mocap_port: int = Field(9870, ge=1, le=65535, description="UDP port the actor listens on (localhost)")
    emulate: bool = Field(
        False, description="run the RigEmulator in the rig actor's process (its operator stand-in confirms)"
    )
    emulator_mav: dict[str, Any] = Field(
        default_factory=dict,
        description="MavConfig fields of the emulated MAV over the emulator's defaults (a sim-to-real gap, "
        "e.g. {airframe: {k_bat: 0.8}, randomisation: {enabled: false}}); its control_hz stays 100",
    )
    auto_reset: bool = Field(False, description="start episodes when the MAV hangs still, not on confirm")
    max_episodes: int | None = Field(
        None, ge=1, description="stop flying after this many episodes in spool_dir's log (a resume counts on)"
    )
    max_episode_steps: int | None = Field(None, ge=1, description="None = the task's own limit")
    spool_dir: str = Field("runs/rig0/spool", description="durable spool of real transitions")
    stop_file: str | None = Field(
        None, description="the e-stop file `tether rig stop` writes on the rig machine; None = its default "
        "($TETHER_STOP_FILE, else ~/.tether/STOP)",
    )  # fmt: skip
    chunk_size: int = Field(16, ge=1, description="transitions per insert call")
    noise: NoiseConfig = NoiseConfig(kind="gaussian", sigma=0.1)
    weights_timeout_s: float = Field(2.0, gt=0, description="between-episode weight refresh wait")
    call_timeout_s: float = Field(5.0, gt=0, description="deadline of each insert and weight call")
    emulator_stale_mocap_s: float = Field(
        0.1, gt=0, le=1.0, description="on the emulator only: mocap older than this trips the safety layer "
        "(a real rig always keeps 0.1 s); wider on a laptop whose CPU the emulator shares with training",
    )  # fmt: skip
    emulator_telemetry_timeout_s: float = Field(
        0.1, gt=0, le=1.0, description="on the emulator only: the telemetry silence that trips the serial "
        "link's guard (a real rig always keeps 0.1 s)",
    )  # fmt: skip
    time_scale: float = Field(
        1.0, gt=0, le=100,
        description="rig seconds per wall second: > 1 only against an emulator on the same scale (the "
        "first reset refuses a mocap on another clock, so a real rig cannot be flown faster)",
    )  # fmt: skip

    @model_validator(mode="after")
    def _emulate_udp(self) -> RigConfig:
        if self.emulate and self.mocap != "udp":
            raise ValueError("rig.emulate streams mocap over UDP: set rig.mocap to 'udp'")
        if self.emulate and self.auto_reset:
            raise ValueError(f"rig.{AUTO_RESET_ON_EMULATOR}")
        if self.emulator_mav and not self.emulate:
            raise ValueError("rig.emulator_mav sets the emulated MAV: it needs rig.emulate: true")
        if "control_hz" in self.emulator_mav:
            raise ValueError("rig.emulator_mav: control_hz is the world rate of the emulator (100 Hz)")
        try:
            self.emulated_mav()  # a bad field is reported here, before the run starts
        except ValidationError as e:
            raise ValueError(format_validation_error("rig.emulator_mav", e)) from None
        return self

    def stale_mocap_s(self) -> float:
        """The stale-mocap limit this rig flies with: the real rig's 0.1 s, or the emulator's own."""
        return self.emulator_stale_mocap_s if self.emulate else SafetyLimits().stale_s

    def telemetry_timeout_s(self) -> float:
        """The serial guard's telemetry limit: the real rig's 0.1 s, or the emulator's own."""
        return self.emulator_telemetry_timeout_s if self.emulate else TELEMETRY_TIMEOUT_S

    def emulated_mav(self) -> MavConfig:
        """The emulated MAV's config: the emulator's defaults with ``emulator_mav`` over them."""
        return emulator_config(self.emulator_mav)


def local_resources(rig: RigConfig | None) -> dict[str, float] | None:
    """Custom resources a local (single-machine) Ray must offer: ``rig: 1`` for an emulated rig."""
    return {"rig": 1.0} if rig is not None and rig.enabled and rig.emulate else None
