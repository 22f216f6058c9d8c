"""The MAV reference policies: the attitude PD holds free flight at 50 Hz and not at 5 Hz (nominal MAV)."""

from __future__ import annotations

import numpy as np

from deploy.policies.mav_baselines import ThrottleHold, free_flight_hold
from envs.mav.config import MavConfig


def test_pd_holds_free_flight_at_50_hz_but_not_at_5_hz():
    rates = free_flight_hold([5.0, 50.0], episodes=8, seed=0)
    assert rates["50hz_nominal"] >= 0.75, rates  # 95 % over 40 episodes when measured
    assert rates["5hz_nominal"] == 0.0, rates  # the unstable hover mode outruns a 0.2 s period
    assert set(rates) == {"5hz_nominal", "5hz_randomised", "50hz_nominal", "50hz_randomised"}


def test_throttle_hold_moves_the_motors_toward_its_target_and_the_servos_to_trim():
    cfg = MavConfig()
    obs = np.zeros((1, 23), np.float32)  # normalised PPM 0 = 1500 us on every channel
    action = ThrottleHold(1750.0, cfg).act(obs)
    assert action[0, 0] == action[0, 1] == 1.0  # 250 us to go: the full 200 us step
    np.testing.assert_allclose(
        action[0, 2:], (np.array(cfg.action.trim_us[2:]) - 1500.0) / cfg.action.zeta_us
    )
