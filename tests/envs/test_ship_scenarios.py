"""Scenario suites, the seeded generator and scenario files (JSON and YAML)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

from envs.ship.scenarios import load_scenarios, parse_scenarios, random_scenarios, save_scenarios, suite

YAML = """
- name: east-offset
  start: {x: 0.0, y: 1500.0, psi: 0.0, u: 7.0}
  target: {x: 1500.0, y: 2500.0}
  obstacles: [[500.0, 1000.0, 500.0, 2000.0]]
  max_time_s: 600
"""


def test_ship_seed_suite_is_the_thesis_test() -> None:
    seed = suite("ship-seed")
    assert [(s.target.x, s.target.y) for s in seed] == [(1500, 500), (1500, 1500), (1500, 2500)]
    assert all((s.start.x, s.start.y, s.start.psi, s.obstacles) == (0, 1500, 0, []) for s in seed)
    with pytest.raises(ValueError, match="unknown scenario suite 'nope'"):
        suite("nope")


def test_random_scenarios_are_seeded_and_in_range(tmp_path: Path) -> None:
    a, b, c = random_scenarios(200, seed=7), random_scenarios(200, seed=7), random_scenarios(200, seed=8)
    assert a == b and a != c
    dist = np.array([np.hypot(s.target.x - s.start.x, s.target.y - s.start.y) for s in a])
    assert dist.min() >= 1000 and dist.max() <= 3000
    assert np.ptp([s.start.psi for s in a]) > 5.5
    path = tmp_path / "random.json"
    save_scenarios(path, a)
    assert load_scenarios(path) == a


def test_yaml_schema_loads(tmp_path: Path) -> None:
    path = tmp_path / "s.yaml"
    path.write_text(YAML)
    (s,) = load_scenarios(path)
    assert (s.name, s.start.y, s.target.y, s.obstacles, s.max_time_s) == (
        "east-offset", 1500.0, 2500.0, [(500.0, 1000.0, 500.0, 2000.0)], 600.0
    )  # fmt: skip


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        ({"start": {"x": 0, "y": 0, "u": 0}}, r"0\.start\.u"),
        ({"target": {"x": float("nan"), "y": 0}}, r"0\.target\.x"),
        ({"obstacles": [[0, 0, 1]]}, r"0\.obstacles\.0"),
        ({"max_time_s": -5}, r"0\.max_time_s"),
        ({"colour": "red"}, r"0\.colour"),
    ],
)
def test_invalid_scenarios_name_the_field(edit: dict, field: str) -> None:
    base = {"name": "x", "start": {"x": 0, "y": 0}, "target": {"x": 1, "y": 1}}
    with pytest.raises(ValidationError, match=field):
        parse_scenarios([{**base, **edit}])


def test_duplicate_names_rejected() -> None:
    one = {"name": "x", "start": {"x": 0, "y": 0}, "target": {"x": 1, "y": 1}}
    with pytest.raises(ValueError, match="unique"):
        parse_scenarios([one, one])


def test_layout_scenarios_are_seeded_valid_and_round_trip(tmp_path):
    from envs.ship.scenarios import layout_scenarios, load_scenarios, save_scenarios

    a = layout_scenarios(30, seed=5)
    assert a == layout_scenarios(30, seed=5) and a != layout_scenarios(30, seed=6)
    assert len({s.name for s in a}) == 30 and all(s.obstacles for s in a)
    piers = layout_scenarios(10, seed=5, layouts=("piers",), max_time_s=900.0)
    assert all(4 <= len(s.obstacles) <= 6 and s.max_time_s == 900.0 for s in piers)  # quay + 3-5 piers
    save_scenarios(tmp_path / "l.json", a)
    assert load_scenarios(tmp_path / "l.json") == a
