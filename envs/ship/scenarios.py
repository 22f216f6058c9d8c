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
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError, field_validator

from envs.documents import (
    DocumentError,
    DocumentLimits,
    check_document,
    dotted,
    load_yaml_limited,
    short,
    yaml_problem,
)
from envs.ship.config import LayoutKind, ObstacleConfig
from envs.ship.layouts import Layouts, generate
from envs.ship.unseen_layouts import generate_unseen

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


SCENARIO_LIMITS = DocumentLimits(max_values=1_000_000, max_chars=16_000_000, max_depth=32)
"""A scenario file: the shipped 300-scenario suites hold ~14 000 values in 280 kB."""


class ScenarioError(ValueError):
    """A scenario file that cannot be read, parsed or validated: one line naming the file and the field."""


def parse_scenarios(data: Any) -> list[Scenario]:
    """Validate a list of scenario mappings; raises ``pydantic.ValidationError`` naming the bad field."""
    scenarios = _LIST.validate_python(data)
    repeated = sorted(name for name, k in Counter(s.name for s in scenarios).items() if k > 1)
    if repeated:
        shown = ", ".join(repr(short(n, 40)) for n in repeated[:5]) + (", ..." if len(repeated) > 5 else "")
        raise ValueError(f"scenario names must be unique, repeated: {shown}")
    return scenarios


def _validation_line(err: ValidationError, data: Any) -> str:
    """``scenario 3 (east-offset): start.u: Input should be greater than 0 (+2 more)``."""
    first = err.errors()[0]
    loc, where = first["loc"], "(top level)"
    if loc and isinstance(loc[0], int):
        item = data[loc[0]] if loc[0] < len(data) else None
        name = item.get("name") if isinstance(item, dict) else None
        where = f"scenario {loc[0]}" + (f" ({short(name, 40)})" if isinstance(name, str) else "")
        if len(loc) > 1:
            where += f": {dotted(loc[1:])}"
    kind = "unknown key" if first["type"] == "extra_forbidden" else short(" ".join(first["msg"].split()), 200)
    more = f" (+{err.error_count() - 1} more)" if err.error_count() > 1 else ""
    return f"{where}: {kind}{more}"


def load_scenarios(path: str | Path) -> list[Scenario]:
    """Read scenarios from a ``.json`` or ``.yaml``/``.yml`` file. Whatever is wrong with the file (it
    cannot be read, is not JSON/YAML, holds a Python tag, is larger or deeper than
    :data:`SCENARIO_LIMITS`, a bad field) raises :class:`ScenarioError`: one line, the file first."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(f"{path}: cannot read the file ({short(str(e), 200)})") from None
    try:
        if path.suffix == ".json":
            try:
                data = json.loads(text)
            except RecursionError:
                raise DocumentError((), SCENARIO_LIMITS.too_deep()) from None
            check_document(data, SCENARIO_LIMITS, hint="")
        else:
            data = load_yaml_limited(text, SCENARIO_LIMITS)
    except DocumentError as e:
        if e.path and isinstance(e.path[0], int):  # the top level is a list: name the scenario
            rest = f": {dotted(e.path[1:])}" if len(e.path) > 1 else ""
            raise ScenarioError(short(f"{path}: scenario {e.path[0]}{rest}: {e.what}", 500)) from None
        raise ScenarioError(short(f"{path}: {e}", 500)) from None
    except json.JSONDecodeError as e:
        where = f"line {e.lineno}, column {e.colno}"
        raise ScenarioError(f"{path}: not valid JSON ({e.msg} at {where})") from None
    except yaml.YAMLError as e:
        raise ScenarioError(f"{path}: not valid YAML ({yaml_problem(e)})") from None
    if not isinstance(data, list):
        raise ScenarioError(f"{path}: the top level must be a list of scenarios")
    try:
        return parse_scenarios(data)
    except ValidationError as e:
        raise ScenarioError(short(f"{path}: {_validation_line(e, data)}", 500)) from None
    except ValueError as e:
        raise ScenarioError(short(f"{path}: {e}", 500)) from None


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
    return _as_scenarios(lay, f"layout-{seed}", max_time_s, speed_mps)


def unseen_layout_scenarios(
    n: int, seed: int, *, max_time_s: float = 600.0, speed_mps: float = 7.0
) -> list[Scenario]:
    """``n`` scenarios among layouts unlike the training generator's (:mod:`envs.ship.unseen_layouts`:
    narrow and bent channels, jetties, a breakwater's gap), for testing only."""
    return _as_scenarios(
        generate_unseen(n, np.random.default_rng(seed)), f"unseen-{seed}", max_time_s, speed_mps
    )


def _as_scenarios(lay: Layouts, prefix: str, max_time_s: float, speed_mps: float) -> list[Scenario]:
    """One scenario per generated layout, named ``PREFIX-000`` on, starting at ``speed_mps``."""
    return [
        Scenario(
            name=f"{prefix}-{i:03d}",
            start=Start(x=lay.start[i, 0], y=lay.start[i, 1], psi=lay.start[i, 2], u=speed_mps),
            target=Point(x=lay.target[i, 0], y=lay.target[i, 1]),
            obstacles=[tuple(seg) for seg in lay.segments[i][lay.valid[i]].tolist()],
            max_time_s=max_time_s,
        )
        for i in range(len(lay.start))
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
