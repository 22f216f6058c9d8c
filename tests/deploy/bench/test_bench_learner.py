"""Smoke test of ``tether bench learner --quick``: every row is printed, every figure is finite and
positive, and each derived figure (ratio to the ceiling, goal met) agrees with the figures it comes from."""

from __future__ import annotations

import json
import math

import pytest

from deploy.bench.learner_speed import CEILING_GOAL, GOAL_BATCHES, QUICK, run_learner_bench
from deploy.bench.report import format_learner_table

pytestmark = [
    pytest.mark.ray,
    pytest.mark.slow,
    pytest.mark.timeout(1200),
]  # compiles 2 graphs, reused by the remote rows

RATES = ("plain_per_s", "eager_per_s", "compiled_per_s", "ceiling_per_s")


def test_quick_learner_bench_prints_every_row(ray_local, capsys):
    result = run_learner_bench(quick=True, as_json=True)
    assert json.loads(capsys.readouterr().out.strip().splitlines()[-1]) == result
    assert [r["batch"] for r in result["batches"]] == list(
        QUICK.batches
    )  # a goal batch, the remote rows' size: 2 graphs
    for r in result["batches"]:
        figures = [
            r[k] for k in (*RATES, "gflops_per_s", "mflops_per_update", "eager_ratio", "compiled_ratio")
        ]
        assert all(math.isfinite(x) and x > 0 for x in figures), r
        assert 1.0 <= r["ceiling_per_s"] <= 1e6, r  # a broken timer is off by 1e3 or more
        assert r["compiled_ratio"] == pytest.approx(r["compiled_per_s"] / r["ceiling_per_s"])
        if r["batch"] in GOAL_BATCHES:
            best = max(r["eager_ratio"], r["compiled_ratio"])
            assert r["goal"] == CEILING_GOAL and r["goal_met"] == (best >= CEILING_GOAL)
        else:
            assert r["goal"] is None and r["goal_met"] is None
    assert [r["compile"] for r in result["remote"]] == [False, True]
    for r in result["remote"]:
        assert math.isfinite(r["ratio"]) and r["updates_ray_per_s"] > 0 and r["updates_local_per_s"] > 0
        assert r["goal"] == 0.95 and r["goal_met"] == (r["ratio"] >= 0.95)

    lines = format_learner_table(result).splitlines()
    for batch in QUICK.batches:
        (row,) = [line for line in lines if line.startswith(f"{batch} (")]
        assert len(row.split()) >= 15, row  # label, 4 rates, 2 ratios, goal and met: no empty cell
    assert sum("ReplayClient" in line for line in lines) == 2
    (split,) = result["split"]  # --quick: the config's default case only
    assert (split["algo"], split["exchange_every"]) == QUICK.split.cases[0]
    assert split["single_per_s"] > 0 and split["split_per_s"] > 0 and split["restarts"] == 0
    assert split["ratio"] == pytest.approx(split["split_per_s"] / split["single_per_s"])
    # DDPG owes an actor step per update: the half took every one (warm-up and each round)
    assert split["actor_steps_taken"] == QUICK.split.warmup_updates + QUICK.split.rounds * QUICK.split.updates
    (row,) = [line for line in lines if line.startswith("DDPG 256-256, batch 128, exchange_every 16")]
    assert row.split()[-1] == f"{split['ratio']:.2f}x"
