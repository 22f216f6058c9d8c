"""Noise-free evaluation reports returns, the env's own success flag and survival to the time limit."""

from __future__ import annotations

import numpy as np
import pytest

from actors.evaluate import EvalResult, evaluate
from distributed.evaluation import selection_key
from envs.ship.baselines import HoldRudder as Hold


def test_success_is_the_envs_flag_at_any_step():
    # every target 500-600 m ahead of or behind a ship at 4-9 m/s for 6 x 5 s: at most 270 m travelled
    kwargs = {
        "max_episode_steps": 6,
        "ship": {"control_period_s": 5.0},
        "goal": {"target_distance_m": [500, 600]},
    }
    far = evaluate("tether/Ship-PathPlanning-v0", Hold(0.0), episodes=8, seed=0, env_kwargs=kwargs)
    assert far.success == [False] * 8 and far.success_rate == 0.0
    assert far.survived == [True] * 8  # nothing ends a path-planning episode before its time limit
    near = {**kwargs, "goal": {"target_distance_m": [500, 600], "success_radius_m": 700.0}}
    hit = evaluate("tether/Ship-PathPlanning-v0", Hold(0.0), episodes=8, seed=0, env_kwargs=near)
    assert hit.success_rate == 1.0
    assert len(hit.returns) == 8 and hit.mean_return == pytest.approx(np.mean(hit.returns))


@pytest.mark.slow
def test_survival_counts_terminated_episodes_and_no_success_without_a_flag():
    # pier layouts: a quay 1.5-2.5 km ahead, 4.2 km of travel in 600 s
    kwargs = {
        "max_episode_steps": 120,
        "ship": {"control_period_s": 5.0},
        "obstacles": {"layouts": ["piers"]},
    }
    straight = evaluate("tether/Ship-ObstacleAvoidance-v0", Hold(0.0), episodes=32, seed=3, env_kwargs=kwargs)
    assert straight.success is None and straight.success_rate is None
    turning = evaluate("tether/Ship-ObstacleAvoidance-v0", Hold(1.0), episodes=32, seed=3, env_kwargs=kwargs)
    # holding full rudder keeps most ships circling in open water; going straight mostly hits a pier
    assert turning.survival_rate > straight.survival_rate + 0.3, (
        turning.survival_rate,
        straight.survival_rate,
    )


def test_selection_key_orders_by_the_chosen_rate_then_return():
    a = EvalResult([1.0, 1.0], [True, False], [True, True])
    b = EvalResult([5.0, 5.0], [False, False], [True, False])
    assert selection_key(b, "return") > selection_key(a, "return")
    assert selection_key(a, "success") > selection_key(b, "success")
    assert selection_key(a, "survival") > selection_key(b, "survival")
    tie = EvalResult([2.0, 2.0], [True, False], [True, True])
    assert selection_key(tie, "success") > selection_key(a, "success")  # same rate, higher return
    none = EvalResult([9.0], None, [True])
    assert selection_key(a, "success") > selection_key(none, "success")
