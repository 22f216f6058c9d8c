"""Typed replay settings (validated; unknown keys rejected by name)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, model_validator

from learner.batch import SOURCES


class ReplayConfig(BaseModel):
    """One table per task; inside a table one ring per source, so sim data never evicts real data."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    capacity: int = Field(300_000, ge=1, description="transitions per source ring per table per shard")
    source_capacity: dict[str, int] = Field(default_factory=dict, description="per-source overrides")
    source_fractions: dict[str, float] = Field(
        default_factory=dict, description="share of each batch per source; empty = uniform over all data"
    )
    prioritized: bool = False
    priority_alpha: float = Field(0.6, ge=0)
    priority_beta: float = Field(0.4, ge=0, le=1)
    priority_eps: float = Field(1e-6, gt=0)
    min_size: int = Field(1000, ge=1, description="no sampling before this many transitions in the table")
    samples_per_insert: float | None = Field(None, gt=0, description="cap on sampled / inserted rows")
    samples_per_insert_buffer: float = Field(10_000, ge=0, description="slack of that cap, in samples")
    shards: int = Field(1, ge=1)
    persist: bool = True
    persist_interval_s: float = Field(5.0, gt=0, description="at most this much data is lost on a crash")
    segment_rows: int = Field(50_000, ge=1, description="rows per append-only segment file")

    @model_validator(mode="after")
    def _known_sources(self) -> ReplayConfig:
        for field in ("source_capacity", "source_fractions"):
            for key in getattr(self, field):
                if key not in SOURCES:
                    raise ValueError(f"replay.{field}: unknown source {key!r} (expected one of {SOURCES})")
        if any(f < 0 for f in self.source_fractions.values()):
            raise ValueError("replay.source_fractions: fractions must be >= 0")
        return self

    def capacity_of(self, source: str) -> int:
        """Ring capacity for ``source``."""
        return self.source_capacity.get(source, self.capacity)
