"""Smoke test of ``tether bench core --quick``: every figure is there and is a positive finite number."""

from __future__ import annotations

import json
import math
from typing import Any

import pytest

from deploy.bench.core import run_core_bench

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
