"""Smoke test of ``tether bench core --quick``: every figure is there, finite, in a sane range, and each
derived figure (ratio, goal met) agrees with the figures it is derived from."""

from __future__ import annotations

import json
import math
from typing import Any

import pytest

from deploy.bench.core import QUICK, run_core_bench

pytestmark = pytest.mark.ray


def _numbers(tree: Any, path: str = "") -> list[tuple[str, float]]:
    if isinstance(tree, dict):
        return [n for k, v in tree.items() for n in _numbers(v, f"{path}.{k}")]
    if isinstance(tree, list):
        return [n for i, v in enumerate(tree) for n in _numbers(v, f"{path}[{i}]")]
    if isinstance(tree, (int, float)) and not isinstance(tree, bool):
        return [(path, float(tree))]
    return []


def test_quick_bench_prints_every_figure(ray_local, capsys):
    result = run_core_bench(quick=True, as_json=True)
    printed = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert printed == result
    replay = {"insert_ray_per_s", "insert_local_per_s", "sample_ray_per_s", "sample_local_per_s"}
    assert replay <= result["replay"].keys() and "sample_goal_met" in result["replay"]
    assert {"updates_ray_per_s", "updates_local_per_s", "ratio", "goal_met"} <= result["learner"].keys()
    assert set(result["acting"]["Pendulum-v1"]) == {
        "envs_per_actor",
        "local_per_s",
        "ray_1_actor_per_s",
        "ray_2_actors_per_s",
    }
    assert {"ring_bytes", "rss_growth_bytes", "raw_bytes", "goal_met"} <= result["memory"].keys()
    assert result["pendulum"] == {"skipped": "quick mode"}
    numbers = _numbers({k: v for k, v in result.items() if k != "machine"})
    assert len(numbers) >= 20
    bad = [(p, x) for p, x in numbers if not (math.isfinite(x) and x > 0)]
    assert not bad, bad
    # a rate off by a factor of 1e3 or more (seconds for ms, a count for a rate) is a broken timer
    rates = [(p, x) for p, x in numbers if p.endswith("_per_s") and not 1.0 <= x <= 1e8]
    assert not rates, rates
    ratios = [(p, x) for p, x in numbers if p.endswith("ratio") and not 1e-3 <= x <= 1e3]
    assert not ratios, ratios

    learner, memory = result["learner"], result["memory"]
    assert learner["ratio"] == pytest.approx(learner["updates_ray_per_s"] / learner["updates_local_per_s"])
    assert learner["goal_met"] == (learner["ratio"] >= learner["goal"])
    assert memory["rows"] == QUICK.memory_rows
    assert memory["ring_ratio"] == pytest.approx(memory["ring_bytes"] / memory["raw_bytes"])
    worst = max(memory["ring_bytes"], memory["rss_growth_bytes"]) / memory["raw_bytes"]
    assert memory["goal_met"] == (worst <= memory["goal"])
    replay = result["replay"]
    assert replay["insert_ratio"] == pytest.approx(replay["insert_ray_per_s"] / replay["insert_local_per_s"])
