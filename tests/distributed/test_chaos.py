"""The chaos soak (``tether bench chaos``), short: ship + MAV on two replay shards, sim actors, a shard, the
weight store and the evaluation killed at random times, the whole run SIGKILLed and resumed; every
transition left on disk is checked, and the resumed run must go on learning where it stopped."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from deploy.bench.chaos import ChaosPlan, run_chaos

pytestmark = [pytest.mark.ray, pytest.mark.slow]


def test_a_run_under_kills_and_a_sigkill_loses_and_corrupts_nothing(tmp_path: Path) -> None:
    # Learning is judged on the ship alone: after 45-100 s of training it beat random by 168-247 in each
    # recorded run, while the MAV's 8-episode return is no signal yet (22.6 in one run, -0.19 and
    # -3.76 below random's 2.47 in two clean CI runs); `tether bench chaos` (240 s + 90 s) judges both.
    plan = ChaosPlan(chaos_s=70.0, kills=10, resume_s=30.0, seed=1, learning_tasks=("Ship-PathPlanning-v0",))
    r = run_chaos(plan, tmp_path / "run", say=lambda _: None)
    assert r["kills"] >= 10 and set(r["kinds"]) == {"sim actor", "shard", "weight store", "evaluation"}
    assert r["invalid_transitions"] == 0, r["invalid_examples"]
    assert r["duplicate_keys"] == 0 and r["corrupt_records"] == 0
    assert r["rows_lost"] <= r["rows_one_persist_interval"]
    assert r["resume_returncode"] == 0, r.get("resume_tail")
    assert all(r["versions_after"][n] > v for n, v in r["versions_before"].items())  # the lineage goes on
    assert r["rows_after_resume"] > r["rows_on_disk_after_sigkill"]  # and so does the replay
    assert r["learning"], (r["eval_return"], r["random_return"])
    assert set(r["eval_return"]) == {"Ship-PathPlanning-v0", "MAV-StringClimb-v0"}  # both still evaluate
    assert all(math.isfinite(v) for v in r["eval_return"].values()), r["eval_return"]
    assert r["passed"]
