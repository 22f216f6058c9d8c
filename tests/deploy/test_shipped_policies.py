"""Every policy in ``deploy/policies/`` still meets its success figure on a small fixed suite (no Ray).

A change to the envs, the actor network or the checkpoint format that breaks a shipped policy fails here.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from actors.scenario_eval import run_scenarios
from deploy.evaluate_checkpoint import load_policy
from deploy.studies.results.fly import figure, fly_policies, setting
from deploy.studies.results.plan import Row, load_plan
from deploy.studies.results.run import OUT
from envs.ship.scenarios import layout_scenarios, load_scenarios, random_scenarios, suite

pytestmark = pytest.mark.slow  # flies whole suites of episodes: in make test, not the unit tier

ROOT = Path(__file__).resolve().parents[2]
POLICIES = ROOT / "deploy" / "policies"
SCENARIOS = ROOT / "envs" / "ship" / "suites"


def _path_planning_suite() -> list:
    """ship-seed plus the first 20 targets of the shipped random suite."""
    return suite("ship-seed") + load_scenarios(SCENARIOS / "ship_random200.json")[:20]


# policy dir -> (its small fixed suite, the minimum successes on it (its measured figure at shipping),
#                how many leading scenarios must all succeed (path planning: the thesis' ship-seed))
SHIP_POLICIES: dict[str, tuple[Callable[[], list], int, int]] = {
    "Ship-PathPlanning-v0": (_path_planning_suite, 21, 3),
    "Ship-ObstacleAvoidance-v0": (lambda: load_scenarios(SCENARIOS / "ship_layouts200.json")[:30], 28, 0),
    "Ship-Docking-v0": (lambda: load_scenarios(SCENARIOS / "ship_piers200.json")[:30], 29, 0),
}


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


@pytest.mark.parametrize("name", sorted(SHIP_POLICIES))
def test_ship_policy_meets_its_success_figure(name: str) -> None:
    policy, cfg, task = load_policy(POLICIES / name)
    tc = next(t for t in cfg.all_tasks() if t.task_name == task)
    make_suite, minimum, leading = SHIP_POLICIES[name]
    results, _ = run_scenarios(tc.env.id, tc.env.kwargs, policy, make_suite())
    assert all(r.success for r in results[:leading]), [r.as_dict() for r in results[:leading]]
    successes = sum(r.success for r in results)
    assert successes >= minimum, [r.name for r in results if not r.success]


# policy dir -> (the EvalResult figure it is judged by, its minimum, episodes, seed)
MAV_POLICIES = {
    "MAV-FreeFlight-v0": ("survival_rate", 0.875, 40, 0),  # 35/40 at shipping (5 Hz free flight held 10 s)
    "MAV-Waypoint-v0": ("success_rate", 0.95, 40, 0),  # 40/40 at shipping (10 Hz, 5 s within 0.1 m)
    "MAV-Waypoint-v0-5hz": ("success_rate", 0.95, 40, 0),  # 40/40 at shipping (5 Hz, 5 s within 0.1 m)
    "MAV-StringClimb-v0": ("mean_return", 800.0, 200, 2),  # 876.5 at shipping (20 Hz); best fixed 74.6
    "MAV-StringClimb-v0-5hz": ("mean_return", 75.0, 200, 2),  # 84.3 at shipping (5 Hz); best fixed 19.8
    "MAV-StringClimb-v0-5hz-tilt80": ("mean_return", 135.0, 200, 2),  # 152.0 at shipping; best fixed 1.12
    "MAV-CylinderClimb-v0": ("mean_return", 180.0, 50, 2),  # 204.3 at shipping (10 Hz); best fixed -0.05
}


@pytest.mark.parametrize("name", sorted(MAV_POLICIES))
def test_mav_policy_meets_its_figure(name: str) -> None:
    from actors.evaluate import evaluate

    policy, cfg, task = load_policy(POLICIES / name)
    tc = next(t for t in cfg.all_tasks() if t.task_name == task)
    figure, minimum, episodes, seed = MAV_POLICIES[name]
    result = evaluate(tc.env.id, policy, episodes=episodes, seed=seed, env_kwargs=tc.env.kwargs)
    assert getattr(result, figure) >= minimum, (result.survived, result.success)


TABLE = json.loads((OUT / "results.json").read_text())["rows"]  # the committed `tether results` table


@pytest.mark.parametrize("row", [r for r in load_plan().rows if r.name in TABLE], ids=lambda r: r.name)
def test_policy_reflies_inside_its_committed_interval_on_the_tables_test_seeds(row: Row) -> None:
    """The claim the results table makes, on its own test seeds and at its full size: re-flown, each
    policy's figure lies inside the committed 95 % interval (flying is deterministic, so it lands on the
    point; the interval, not the point, is the threshold, so float drift across machines does not fail it)."""
    record = TABLE[row.name]
    for folder, result in fly_policies(setting(row), record["episodes"]).items():
        committed = record["policies"][folder]
        assert committed["low"] <= figure(result, row.metric) <= committed["high"], (folder, committed)
