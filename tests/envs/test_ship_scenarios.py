"""Scenario suites, the seeded generator and scenario files (JSON and YAML)."""

from __future__ import annotations

import time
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


# --- a scenario file that cannot be used is one bounded line naming the file and the scenario --------

BOMB = "".join(
    f"    l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 9) if i else ', '.join(['lol'] * 9)}]\n" for i in range(9)
)  # 9 ** 9 = 387 million values once expanded


def _load_error(tmp_path: Path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text)
    start = time.monotonic()
    with pytest.raises(ValueError) as err:
        load_scenarios(path)
    message = str(err.value)
    assert time.monotonic() - start < 10
    assert message.startswith(f"{path}: ") and "\n" not in message and len(message) < 500, message[:1000]
    return message[len(f"{path}: ") :]


def test_a_python_tag_is_refused_as_a_one_line_error(tmp_path) -> None:
    message = _load_error(tmp_path, "tag.yaml", "- !!python/object/apply:os.system [echo pwned]\n")
    assert message == (
        "not valid YAML (could not determine a constructor for the tag "
        "'tag:yaml.org,2002:python/object/apply:os.system' at line 1, column 3)"
    )


def test_an_alias_bomb_is_refused_before_it_expands(tmp_path) -> None:
    text = f"{YAML}  extra:\n{BOMB}"
    message = _load_error(tmp_path, "bomb.yaml", text)
    assert message == (
        "scenario 0: extra.l6: the document expands to more than 1,000,000 values (a YAML alias bomb?)"
    )


def test_a_bomb_of_invalid_scenarios_gives_a_short_message(tmp_path) -> None:
    # every scenario is the same bad one: 5 000 errors, once all printed, pydantic's input excerpts included
    bad = "- &s {name: x, start: {x: 0, y: 0, u: -1}, target: {x: 1, y: 1}}\n" + "- *s\n" * 5000
    message = _load_error(tmp_path, "many.yaml", bad)
    assert message == "scenario 0 (x): start.u: Input should be greater than 0 (+5000 more)"
    names = "".join(
        f"- {{name: n{i % 100}, start: {{x: 0, y: 0}}, target: {{x: 1, y: 1}}}}\n" for i in range(300)
    )
    message = _load_error(tmp_path, "names.yaml", names)
    assert message == "scenario names must be unique, repeated: 'n0', 'n1', 'n10', 'n11', 'n12', ..."


@pytest.mark.parametrize("name", ["deep.yaml", "deep.json"])
def test_deep_nesting_is_refused_not_a_recursion_error(tmp_path, name) -> None:
    message = _load_error(tmp_path, name, "[" * 10_000 + "]" * 10_000)
    where = "" if name.endswith(".json") else "scenario 0: 0.0.0.0.0.0... (32 levels): "
    assert message == f"{where}nested more than 32 levels deep"
    message = _load_error(
        tmp_path, "chain.yaml", "".join(f"- &a{i} [{f'*a{i - 1}' if i else 1}]\n" for i in range(40))
    )
    assert message == "scenario 31: 0: nested more than 32 levels deep"


def test_a_recursive_alias_is_refused(tmp_path) -> None:
    message = _load_error(tmp_path, "loop.yaml", "- &a {name: x, start: *a, target: {x: 1, y: 1}}\n")
    assert message == "scenario 0: start: the document contains itself (a recursive YAML alias)"


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            "- name: x\n  start: {x: 0, y: 0, speed: 3}\n  target: {x: 1, y: 1}\n",
            "scenario 0 (x): start.speed: unknown key",
        ),
        (
            YAML + "- name: west\n  start: {x: 0, y: 0}\n  target: {x: .inf, y: 1}\n",
            "scenario 1 (west): target.x: Input should be a finite number",
        ),
        ("name: x\n", "the top level must be a list of scenarios"),
        ("", "the top level must be a list of scenarios"),
        ("- [1, 2\n", "not valid YAML (expected ',' or ']', but got '<stream end>' at line 2, column 1)"),
    ],
)
def test_a_bad_field_names_the_scenario_and_the_field(tmp_path, text, expected) -> None:
    assert _load_error(tmp_path, "s.yaml", text) == expected


def test_a_file_that_cannot_be_read_is_named(tmp_path) -> None:
    assert _load_error(tmp_path, "broken.json", '[{"name": "a"') == (
        "not valid JSON (Expecting ',' delimiter at line 1, column 14)"
    )
    (tmp_path / "binary.yaml").write_bytes(b"\xff\xfe")
    with pytest.raises(ValueError, match=r"binary\.yaml: cannot read the file \('utf-8' codec can't decode"):
        load_scenarios(tmp_path / "binary.yaml")
    with pytest.raises(ValueError, match=rf"^{tmp_path}: cannot read the file \(\[Errno 21\] Is a directory"):
        load_scenarios(tmp_path)
    with pytest.raises(ValueError, match=r"missing\.yaml: no such file$"):
        load_scenarios(tmp_path / "missing.yaml")


def test_the_shipped_suites_fit_the_limits() -> None:
    shipped = sorted((Path(__file__).resolve().parents[2] / "envs" / "ship" / "suites").glob("*.json"))
    assert len(shipped) >= 8
    assert all(len(load_scenarios(path)) >= 100 for path in shipped)
