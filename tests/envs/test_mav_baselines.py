"""The MAV reference controllers: a fixed throttle moves the motors to its target within the envelope."""

from __future__ import annotations

import numpy as np

from envs.mav.baselines import ThrottleHold, UniformRandom
from envs.mav.config import MavConfig


def test_throttle_hold_moves_the_motors_toward_its_target_and_the_servos_to_trim():
    cfg = MavConfig()
    obs = np.zeros((1, 23), np.float32)  # normalised PPM 0 = 1500 us on every channel
    action = ThrottleHold(1750.0, cfg).act(obs)
    assert action[0, 0] == action[0, 1] == 1.0  # 250 us to go: the full 200 us step
    np.testing.assert_allclose(action[0, 2:], (np.array(cfg.action.trim_us[2:]) - 1500.0) / cfg.ppm_step_us)
    fast = MavConfig(control_hz=50.0)  # 20 us a step in the rig's envelope: 50 us to go saturates
    assert ThrottleHold(1550.0, fast).act(obs)[0, 0] == 1.0
    assert ThrottleHold(1510.0, fast).act(obs)[0, 0] == 0.5


def test_uniform_random_draws_act_dim_columns_in_range_and_repeats_by_seed() -> None:
    obs = np.zeros((5, 23))
    ship = UniformRandom(3, act_dim=1).act(obs)
    assert ship.shape == (5, 1) and UniformRandom(3).act(obs).shape == (5, 4)
    assert np.all(np.abs(ship) <= 1.0) and ship.dtype == np.float32
    assert np.array_equal(ship, UniformRandom(3, act_dim=1).act(obs))
    assert not np.array_equal(ship, UniformRandom(4, act_dim=1).act(obs))
