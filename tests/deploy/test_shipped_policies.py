"""Every policy in ``deploy/policies/`` still makes the claim the results table gives it, re-flown on the
table's pre-stated test seeds (no Ray), and the shipped scenario suites are the generated ones.

A change to the envs, the actor network or the checkpoint format that breaks a shipped policy fails here.
"""

from __future__ import annotations

import json
from concurrent.futures import Future
from pathlib import Path

import numpy as np
import pytest

from actors.evaluate import EvalResult
from deploy.studies.results.fly import figure
from deploy.studies.results.plan import Row, load_plan
from deploy.studies.results.run import OUT
from envs.ship.scenarios import layout_scenarios, load_scenarios, random_scenarios

pytestmark = pytest.mark.slow  # flies whole suites of episodes: in make test, not the unit tier

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "envs" / "ship" / "suites"


def test_random_suite_is_the_generated_one() -> None:
    scenarios = load_scenarios(SCENARIOS / "ship_random200.json")
    assert len(scenarios) == 200
    starts = np.array([[s.start.x, s.start.y] for s in scenarios])
    targets = np.array([[s.target.x, s.target.y] for s in scenarios])
    dist = np.hypot(*(targets - starts).T)
    assert dist.min() >= 1000.0 and dist.max() <= 3000.0


def test_layout_suites_are_the_generated_ones() -> None:
    assert load_scenarios(SCENARIOS / "ship_layouts200.json") == layout_scenarios(200, seed=7)
    assert load_scenarios(SCENARIOS / "ship_piers200.json") == layout_scenarios(
        200, seed=7, layouts=("piers",)
    )


def test_validation_suites_are_the_generated_ones_and_share_nothing_with_the_test_suites() -> None:
    validation = {
        "ship_layouts_val100.json": layout_scenarios(100, seed=123),
        "ship_layouts_val300.json": layout_scenarios(300, seed=123),
        "ship_piers_val100.json": layout_scenarios(100, seed=123, layouts=("piers",)),
        "ship_piers_val300.json": layout_scenarios(300, seed=123, layouts=("piers",)),
        "ship_random_val300.json": random_scenarios(300, seed=123),
    }
    tests = [s for f in ("ship_layouts200.json", "ship_piers200.json", "ship_random200.json")
             for s in load_scenarios(SCENARIOS / f)]  # fmt: skip
    for name, generated in validation.items():
        assert load_scenarios(SCENARIOS / name) == generated, name
        assert not {s.model_dump_json() for s in generated} & {s.model_dump_json() for s in tests}, name


TABLE = json.loads((OUT / "results.json").read_text())["rows"]  # the committed `tether results` table


@pytest.mark.timeout(600)  # the re-flights run in the background all session; a row waits for its own
@pytest.mark.parametrize("row", [r for r in load_plan().rows if r.name in TABLE], ids=lambda r: r.name)
def test_policy_reflies_inside_its_committed_interval_on_the_tables_test_seeds(
    row: Row, reflown: dict[tuple[str, str], Future[EvalResult]]
) -> None:
    """The claim the results table makes, on its own test seeds and at its full size: re-flown, each
    policy's figure lies inside the committed 95 % interval (flying is deterministic, so it lands on the
    point; the interval, not the point, is the threshold, so float drift across machines does not fail it).
    The flights are ``tests/conftest.py``'s, started at collection."""
    record = TABLE[row.name]
    for folder in row.policies:
        committed, result = record["policies"][folder], reflown[row.name, folder].result()
        assert committed["low"] <= figure(result, row.metric) <= committed["high"], (folder, committed)
