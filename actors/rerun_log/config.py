"""The ``rerun:`` section of a run's config: where the recording goes and how much of the rollouts."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

Mode = Literal["save", "spawn", "connect", "serve", "off"]


class RerunConfig(BaseModel):
    """Rerun logging of a run. The driver fills ``recording_id`` and ``rrd_dir`` before actors start."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    mode: Mode = Field("save", description="save: .rrd files in RUN_DIR/rerun; off: nothing is logged")
    address: str | None = Field(
        None, description="connect: HOST:PORT or a rerun+http:// URL; serve: the bind IP (127.0.0.1)"
    )
    application_id: str = "tether"
    recording_id: str | None = Field(None, description="None: the driver draws one per run")
    rrd_dir: str | None = Field(None, description="save: where each process writes NAME.rrd")
    grpc_port: int = Field(9876, ge=1, le=65535, description="spawn/serve: the viewer's gRPC port")
    web_port: int = Field(9090, ge=1, le=65535, description="serve: the web viewer's HTTP port")
    env_indices: tuple[int, ...] = Field((0,), description="which envs of an actor's batch are logged")
    every_k_episodes: int = Field(10, ge=1, description="log one episode in k of each logged env")
    every_n_steps: int = Field(1, ge=1, description="log every n-th step of a logged episode")
    log_all: bool = Field(False, description="every env, every episode, every step (hardware actor)")
    trail_points: int = Field(300, ge=2, description="trajectory points kept per episode")
    flush_every_s: float = Field(2.0, gt=0, description="flush the sink at most this often")
    connect_timeout_s: float = Field(0.5, gt=0, description="probe a viewer this long before connecting")
    max_errors: int = Field(50, ge=1, description="after this many sink errors a logger turns itself off")

    @field_validator("mode", mode="before")
    @classmethod
    def _yaml_off(cls, value: object) -> object:
        """YAML 1.1 reads an unquoted ``off`` as ``False``: take it as the mode it meant."""
        return "off" if value is False else value
