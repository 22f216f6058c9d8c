"""Evaluation scenarios: a validated schema, named suites, a seeded generator and JSON/YAML files.

A scenario is applied with ``env.reset(options={"scenario": scenario})`` (a vector env also takes a
list, one per copy). The schema (YAML or JSON, a list of these)::

    - name: east-offset
      start: {x: 0.0, y: 1500.0, psi: 0.0, u: 7.0}     # m, m, rad (0 = north), m/s
      target: {x: 1500.0, y: 2500.0}                   # m
      obstacles: [[500.0, 1000.0, 500.0, 2000.0]]      # segments x1, y1, x2, y2 in m (may be empty)
      max_time_s: 600
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, field_validator

from envs.ship.config import LayoutKind, ObstacleConfig
from envs.ship.layouts import generate

Segment = tuple[float, float, float, float]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Start(_Strict):
    """Initial pose and surge speed."""

    x: float
    y: float
    psi: float = 0.0
    u: float = Field(7.0, gt=0)


class Point(_Strict):
    """A position in metres (x north, y east)."""

    x: float
    y: float


class Scenario(_Strict):
    """One evaluation run: start, target, dock segments and the time limit."""

    name: str = Field(min_length=1)
    start: Start
    target: Point
    obstacles: list[Segment] = []
    max_time_s: float = Field(600.0, gt=0)

    @field_validator("obstacles")
    @classmethod
    def _finite(cls, value: list[Segment]) -> list[Segment]:
        if not all(math.isfinite(c) for seg in value for c in seg):
            raise ValueError("obstacles must hold finite numbers")
        return value


_LIST = TypeAdapter(list[Scenario])


def parse_scenarios(data: Any) -> list[Scenario]:
    """Validate a list of scenario mappings; raises ``pydantic.ValidationError`` naming the bad field."""
    scenarios = _LIST.validate_python(data)
    names = [s.name for s in scenarios]
    if len(set(names)) != len(names):
        raise ValueError(f"scenario names must be unique, got {names}")
    return scenarios


def load_scenarios(path: str | Path) -> list[Scenario]:
    """Read scenarios from a ``.json`` or ``.yaml``/``.yml`` file."""
    path = Path(path)
    text = path.read_text()
    data = json.loads(text) if path.suffix == ".json" else yaml.safe_load(text)
    return parse_scenarios(data)


def save_scenarios(path: str | Path, scenarios: list[Scenario]) -> None:
    """Write scenarios as a JSON list (readable by :func:`load_scenarios`)."""
    Path(path).write_text(json.dumps([s.model_dump() for s in scenarios], indent=2) + "\n")


def random_scenarios(
    n: int, seed: int, *, distance_m: tuple[float, float] = (1000.0, 3000.0), max_time_s: float = 900.0
) -> list[Scenario]:
    """``n`` obstacle-free scenarios: start in a 2 km square, any heading, target 1-3 km at any bearing."""
    rng = np.random.default_rng(seed)
    start = rng.uniform(-1000.0, 1000.0, (n, 2))
    psi, bearing = rng.uniform(-np.pi, np.pi, n), rng.uniform(-np.pi, np.pi, n)
    dist = rng.uniform(*distance_m, n)
    target = start + dist[:, None] * np.stack([np.cos(bearing), np.sin(bearing)], -1)
    return [
        Scenario(
            name=f"random-{seed}-{i:03d}",
            start=Start(x=start[i, 0], y=start[i, 1], psi=psi[i]),
            target=Point(x=target[i, 0], y=target[i, 1]),
            max_time_s=max_time_s,
        )
        for i in range(n)
    ]


def layout_scenarios(
    n: int,
    seed: int,
    *,
    layouts: tuple[LayoutKind, ...] = ("channel", "piers", "random"),
    max_time_s: float = 600.0,
    speed_mps: float = 7.0,
) -> list[Scenario]:
    """``n`` scenarios among generated dock layouts (:mod:`envs.ship.layouts`), the training generator's
    kinds, rotations and shifts, starting at ``speed_mps``; the target is the layout's own (the far end
    of a channel, a pier slot, 3 km past random segments)."""
    lay = generate(n, np.random.default_rng(seed), ObstacleConfig(layouts=layouts))
    return [
        Scenario(
            name=f"layout-{seed}-{i:03d}",
            start=Start(x=lay.start[i, 0], y=lay.start[i, 1], psi=lay.start[i, 2], u=speed_mps),
            target=Point(x=lay.target[i, 0], y=lay.target[i, 1]),
            obstacles=[tuple(seg) for seg in lay.segments[i][lay.valid[i]].tolist()],
            max_time_s=max_time_s,
        )
        for i in range(n)
    ]


def _seed_suite() -> list[Scenario]:
    """The thesis' tests: start (0, 1500) heading north, targets west-offset, ahead and east-offset."""
    start = Start(x=0.0, y=1500.0, psi=0.0, u=7.0)
    targets = {"west-offset": 500.0, "ahead": 1500.0, "east-offset": 2500.0}
    return [Scenario(name=k, start=start, target=Point(x=1500.0, y=y)) for k, y in targets.items()]


SUITES = {"ship-seed": _seed_suite}


def suite(name: str) -> list[Scenario]:
    """The named scenario suite (``ship-seed``)."""
    if name not in SUITES:
        raise ValueError(f"unknown scenario suite {name!r}; known: {sorted(SUITES)}")
    return SUITES[name]()
