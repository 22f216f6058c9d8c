"""When a run's status is due, the rates it shows, and which limit a run has reached."""

from __future__ import annotations

import json

import pytest

from distributed.config import RunConfig
from distributed.status import Progress, StatusClock


def test_a_status_is_due_every_interval_with_the_rates_since_the_last():
    clock = StatusClock(every_s=2.0, t0=10.0, updates=50)  # a resumed run: 50 updates before this start
    assert clock.rates(11.9, env_steps=100, updates=60) is None
    assert clock.rates(12.0, env_steps=100, updates=60) == pytest.approx((50.0, 5.0))
    assert clock.rates(13.0, env_steps=400, updates=90) is None  # counted from the status just given
    assert clock.rates(16.0, env_steps=500, updates=100) == pytest.approx((100.0, 10.0))


def test_the_limit_a_run_has_reached_is_named():
    run = RunConfig(max_env_steps=1000, max_seconds=60.0)
    assert run.limit_reached(999, 59.9) is None
    assert run.limit_reached(1000, 0.0) == "reached max_env_steps=1000"
    assert run.limit_reached(0, 60.0) == "reached max_seconds=60"
    assert RunConfig(max_env_steps=None).limit_reached(10**9, 10**9) is None


SNAPSHOT = {"env_steps_per_s": 150.0, "updates_per_s": 140.0, "tasks": {}}


def test_the_bar_runs_over_env_steps_or_over_seconds_when_only_time_limits_the_run(tmp_path):
    now = [100.0]
    by_steps = Progress(tmp_path, 5000, enabled=True, total_seconds=900.0, clock=lambda: now[0])  # steps win
    by_steps.update(1234, SNAPSHOT)
    assert (by_steps.bar.total, by_steps.bar.unit, by_steps.bar.n) == (5000, "step", 1234)
    by_steps.close()
    by_time = Progress(tmp_path, None, enabled=True, total_seconds=900.0, clock=lambda: now[0])
    now[0] += 61.4
    by_time.update(1234, SNAPSHOT)
    assert (by_time.bar.total, by_time.bar.unit, by_time.bar.n) == (900, "s", 61)
    now[0] += 5000.0  # past the limit (the run's shutdown): the bar stays full, not over
    by_time.update(99999, SNAPSHOT)
    assert by_time.bar.n == 900
    by_time.close()
    lines = [json.loads(x) for x in (tmp_path / "metrics.jsonl").read_text().splitlines()]
    assert [round(x["t"], 1) for x in lines] == [0.0, 61.4, 5061.4]
