"""The ship reference controllers: an opening rudder held per row, then the policy."""

from __future__ import annotations

import numpy as np

from envs.ship.baselines import HoldRudder, RudderThenPolicy


def test_the_opening_rudder_is_held_for_each_rows_own_steps_then_the_policy_acts():
    mixed = RudderThenPolicy(np.array([1.0, -0.5]), np.array([1, 2]), HoldRudder(0.25))
    obs = np.zeros((2, 3))
    assert mixed.act(obs)[:, 0].tolist() == [1.0, -0.5]
    assert mixed.act(obs)[:, 0].tolist() == [0.25, -0.5]
    assert mixed.act(obs)[:, 0].tolist() == [0.25, 0.25]
