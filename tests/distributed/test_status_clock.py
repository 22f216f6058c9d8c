"""When a run's status is due, the rates it shows, and which limit a run has reached."""

from __future__ import annotations

import pytest

from distributed.config import RunConfig
from distributed.status import StatusClock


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
