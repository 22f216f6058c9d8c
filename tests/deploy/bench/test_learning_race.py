"""The learning race's verdict (``tether bench learning``): medians over seeds, runs that never reached
the threshold, and the ratio against the goal. The race itself is a benchmark (it prints, never tests)."""

from __future__ import annotations

import pytest

from deploy.bench.learning import LEARNING_GOAL, race_lines, race_verdict


def _run(seed: int, wall_s: float | None) -> dict:
    if wall_s is None:
        return {"seed": seed, "reached": False, "best_eval_return": -480.0}
    return {"seed": seed, "reached": True, "wall_s": wall_s, "env_steps": 1000 * seed + 7000}


def test_the_ratio_is_of_the_medians_and_a_run_that_never_reached_counts_as_the_slowest():
    runs = {
        "tether": [_run(0, 30.0), _run(1, 50.0), _run(2, None)],  # median: 50 (the miss sorts last)
        "sb3_zoo": [_run(0, 90.0), _run(1, 60.0), _run(2, 120.0)],  # median: 90
    }
    v = race_verdict(runs, cap_s=240.0)
    assert v["medians_s"] == {"tether": 50.0, "sb3_zoo": 90.0}
    assert v["ratio"] == pytest.approx(50 / 90) and not v["ratio_is_upper_bound"]
    assert v["goal_met"] is (50 / 90 <= LEARNING_GOAL)  # 0.56x: missed against 0.5x


def test_an_sb3_median_past_the_cap_makes_the_ratio_an_upper_bound_and_ours_a_miss_makes_it_none():
    runs = {"tether": [_run(0, 40.0), _run(1, 44.0)], "sb3_zoo": [_run(0, 100.0), _run(1, None)]}
    v = race_verdict(runs, cap_s=200.0)  # SB3's median averages 100 and "never": more than the cap
    assert v["medians_s"] == {"tether": 42.0, "sb3_zoo": None}
    assert v["ratio"] == pytest.approx(42 / 200) and v["ratio_is_upper_bound"] and v["goal_met"]
    missed = race_verdict({"tether": [_run(0, None)], "sb3_zoo": [_run(0, 50.0)]}, cap_s=200.0)
    assert missed["ratio"] is None and not missed["goal_met"] and missed["medians_s"]["tether"] is None


def test_the_table_names_every_seed_the_medians_and_the_verdict():
    runs = {"tether": [_run(0, 31.4), _run(1, None)], "sb3_zoo": [_run(0, 62.0), _run(1, 58.0)]}
    r = {"threshold": -200.0, "cap_s": 240.0, "eval_every_s": 5.0, "eval_episodes": 10, "goal": 0.5}
    lines = race_lines({**r, "runs": runs, **race_verdict(runs, 240.0)})
    assert lines[0].startswith("Pendulum-v1 to a 10-episode eval >= -200 (evaluated every 5 s)")
    assert lines[2].split() == ["0", "31", "s", "(7,000", "steps)", "62", "s", "(7,000", "steps)"]
    assert lines[3].split() == ["1", ">", "240", "s", "(best", "-480)", "58", "s", "(8,000", "steps)"]
    assert lines[4].split() == ["median", ">", "240", "s", "60", "s"]
    assert lines[5] == "ratio of medians: -; goal <= 0.5x: NO"


def test_the_split_side_is_a_third_column_and_its_ratio_is_over_one_learner():
    runs = {
        "tether": [_run(0, 40.0), _run(1, 50.0), _run(2, 60.0)],
        "sb3_zoo": [_run(0, 90.0), _run(1, 60.0), _run(2, 120.0)],
        "tether_split": [_run(0, 30.0), _run(1, None), _run(2, 35.0)],  # median 35 (the miss sorts last)
    }
    v = race_verdict(runs, cap_s=240.0)
    assert v["medians_s"]["tether_split"] == 35.0 and v["split_ratio"] == pytest.approx(35 / 50)
    assert v["ratio"] == pytest.approx(50 / 90)  # the goal's ratio is one learner's, as before
    r = {"threshold": -200.0, "cap_s": 240.0, "eval_every_s": 5.0, "eval_episodes": 10, "goal": 0.5}
    lines = race_lines({**r, "runs": runs, **v})
    assert "tether, learner.split" in lines[1]
    assert lines[3].split() == "1 50 s (8,000 steps) 60 s (8,000 steps) > 240 s (best -480)".split()
    assert lines[5].split() == ["median", "50", "s", "90", "s", "35", "s"]
    assert lines[-1] == "learner.split over one learner, ratio of medians: 0.70x"
    assert race_verdict({k: runs[k] for k in ("tether", "sb3_zoo")}, 240.0)["split_ratio"] is None
