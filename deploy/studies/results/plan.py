"""The results plan (``plan.yaml``): every row of the table, stated before anything is flown."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, model_validator

PLAN = Path(__file__).with_name("plan.yaml")

Metric = Literal["success_rate", "survival_rate", "mean_return"]
Baseline = Literal[
    "random", "best_fixed_throttle", "attitude_pd", "straight", "full_rudder", "steer_to_target"
]
SuiteKind = Literal["random", "layouts", "piers", "unseen", "ship-seed"]


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class TestDraw(_Frozen):
    """What a row flies: ``episodes`` MAV episodes from ``seed`` or, with ``suite``, as many ship scenarios
    (``random`` targets, ``layouts``, ``piers``, or ``unseen``: layouts unlike the training generator's)
    drawn with ``seed``; or the fixed thesis ``ship-seed``
    suite, which has neither."""

    episodes: int | None = Field(None, gt=0)
    suite: SuiteKind | None = None
    seed: int | None = None

    @model_validator(mode="after")
    def _one_kind(self) -> TestDraw:
        fixed = self.suite == "ship-seed"
        if (self.seed is None, self.episodes is None) != (fixed, fixed):
            raise ValueError("every draw but the fixed ship-seed suite needs episodes and a seed, it neither")
        return self


class Goal(_Frozen):
    """``text`` as the README states it; met when the figure is >= ``at_least`` plus ``weights`` times
    the baselines' figures (e.g. ``{best_fixed_throttle: 3}``: 3 x the best fixed throttle)."""

    text: str
    at_least: float = 0.0
    weights: dict[Baseline, float] = {}


class Row(_Frozen):
    """One row: the shipped policy folders (one per training seed), the task's cast, the figure and its
    goal, the test draw, the baselines flown beside it and an SB3 figure recorded elsewhere."""

    name: str
    cast: Literal["trained", "rig envelope"] = "trained"
    policies: list[str] = Field(min_length=1)
    what: str
    metric: Metric
    test: TestDraw
    goal: Goal | None = None
    baselines: list[Baseline] = []
    pd_height_m: float | None = None
    env_overrides: dict = {}
    sb3: str = "not run"

    @model_validator(mode="after")
    def _goal_baselines_flown(self) -> Row:
        missing = set(self.goal.weights if self.goal else ()) - set(self.baselines)
        if missing:
            raise ValueError(f"{self.name}: the goal needs baselines that are not flown: {sorted(missing)}")
        if ("attitude_pd" in self.baselines) != (self.pd_height_m is not None):
            raise ValueError(f"{self.name}: attitude_pd needs pd_height_m, and only it")
        return self


class Quick(_Frozen):
    """``--quick``: ``episodes`` episodes (or scenarios) of each of ``rows``."""

    rows: list[str] = Field(min_length=1)
    episodes: int = Field(gt=0)


class Plan(_Frozen):
    """The whole plan: when its seeds were fixed, the bootstrap's seed, the fixed throttles swept for the
    best one, the rows and the quick subset."""

    fixed_on: str
    statement: str
    bootstrap_seed: int
    throttles_us: list[float] = Field(min_length=1)
    rows: list[Row] = Field(min_length=1)
    quick: Quick

    @model_validator(mode="after")
    def _names(self) -> Plan:
        names = [r.name for r in self.rows]
        if len(set(names)) != len(names):
            raise ValueError("row names must be unique")
        if unknown := set(self.quick.rows) - set(names):
            raise ValueError(f"quick.rows: no such rows {sorted(unknown)}")
        return self

    def seeds(self) -> set[int]:
        """Every test seed the plan flies."""
        return {r.test.seed for r in self.rows if r.test.seed is not None}


def load_plan(path: Path = PLAN) -> Plan:
    """The plan in ``path`` (default: the committed ``plan.yaml``), validated."""
    return Plan.model_validate(yaml.safe_load(path.read_text()))
