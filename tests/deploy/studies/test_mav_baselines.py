"""The MAV baseline study: the attitude PD holds free flight at 50 Hz and not at 5 Hz (nominal MAV)."""

from __future__ import annotations

import math

import pytest

from deploy.studies.mav_baselines import free_flight_hold, sweep
from envs.mav.config import PER_STEP_CAST

pytestmark = pytest.mark.slow  # flies whole suites of episodes: in make test, not the unit tier


def test_pd_holds_free_flight_at_50_hz_but_not_at_5_hz_in_the_older_cast():
    """The reading before the shared envelope: 200 us per step at any rate (10 000 us/s at 50 Hz)."""
    rates = free_flight_hold([5.0, 50.0], episodes=8, seed=0, action=PER_STEP_CAST)
    assert rates["50hz_nominal"] >= 0.75, rates  # 95 % over 40 episodes when measured
    assert rates["5hz_nominal"] == 0.0, rates  # the unstable hover mode outruns a 0.2 s period
    assert set(rates) == {"5hz_nominal", "5hz_randomised", "50hz_nominal", "50hz_randomised"}


def test_the_rigs_envelope_takes_the_pds_authority_at_10_hz():
    """Inside the rig's 1000 us/s the same PD holds no free flight at 10 Hz, where the older cast (2000 us/s
    there) held 6 of 8; at 50 Hz it still holds some."""
    rig = free_flight_hold([10.0, 50.0], episodes=8, seed=0)
    older = free_flight_hold([10.0], episodes=8, seed=0, action=PER_STEP_CAST)
    assert rig["10hz_nominal"] == 0.0 and older["10hz_nominal"] >= 0.5, (rig, older)
    assert rig["50hz_nominal"] >= 0.5, rig  # 5 of 8 when measured (inside the envelope, with the PPM frame)


def test_the_sweep_scores_every_throttle_and_random_in_the_envs_cast():
    """Each throttle holds its PPM as fast as the env's own cast allows (its config, here the rig's)."""
    kwargs = {"config": {"control_hz": 10.0}, "max_episode_steps": 20}
    out = sweep([1100.0, 1900.0], episodes=2, seed=0, env_kwargs=kwargs)
    assert set(out) == {"throttle_1100", "throttle_1900", "random"}
    assert all(math.isfinite(v) for v in out.values()), out
