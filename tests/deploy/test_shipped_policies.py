"""Every policy in ``deploy/policies/`` still meets its success figure on a small fixed suite (no Ray).

A change to the envs, the actor network or the checkpoint format that breaks a shipped policy fails here.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from deploy.evaluate_checkpoint import load_policy
from deploy.ship_eval import run_scenarios
from envs.ship.scenarios import load_scenarios, suite

POLICIES = Path(__file__).resolve().parents[2] / "deploy" / "policies"
RANDOM_SUITE = POLICIES / "scenarios" / "ship_random200.json"

# policy dir -> minimum successes on _ship_suite() (23 scenarios): its measured figure at shipping
SHIP_POLICIES = {"Ship-PathPlanning-v0": 21}


def _ship_suite() -> list:
    """ship-seed plus the first 20 targets of the shipped random suite."""
    return suite("ship-seed") + load_scenarios(RANDOM_SUITE)[:20]


def test_random_suite_is_the_generated_one() -> None:
    scenarios = load_scenarios(RANDOM_SUITE)
    assert len(scenarios) == 200
    starts = np.array([[s.start.x, s.start.y] for s in scenarios])
    targets = np.array([[s.target.x, s.target.y] for s in scenarios])
    dist = np.hypot(*(targets - starts).T)
    assert dist.min() >= 1000.0 and dist.max() <= 3000.0


@pytest.mark.parametrize("name", sorted(SHIP_POLICIES))
def test_ship_policy_meets_its_success_figure(name: str) -> None:
    policy, cfg, task = load_policy(POLICIES / name)
    tc = next(t for t in cfg.all_tasks() if t.task_name == task)
    scenarios = _ship_suite()
    results, _ = run_scenarios(tc.env.id, tc.env.kwargs, policy, scenarios)
    seed_results = results[:3]
    assert all(r.success for r in seed_results), [r.as_dict() for r in seed_results]
    successes = sum(r.success for r in results)
    assert successes >= SHIP_POLICIES[name], [r.name for r in results if not r.success]
