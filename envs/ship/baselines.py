"""Reference controllers for the ship: a held rudder, steering straight at the target, and a held rudder
for a while before a policy takes over (the opening manoeuvres that ``deploy/studies/ship_baselines.py``
tries on a policy's misses). Each has ``act(obs) -> actions`` on batches of observations, as a policy has.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from envs.ship.state_layout import PSI_ERR_OBS


class Policy(Protocol):
    """Anything that maps a batch of observations to a batch of actions."""

    def act(self, obs: NDArray[np.floating]) -> NDArray[np.float32]: ...


class HoldRudder:
    """The same rudder command (in [-1, 1]) at every step."""

    def __init__(self, rudder: float) -> None:
        self.rudder = rudder

    def act(self, obs: NDArray[np.floating]) -> NDArray[np.float32]:
        """One action per observation row."""
        return np.full((len(obs), 1), self.rudder, np.float32)


class SteerToTarget:
    """Rudder proportional to the heading error to the target (obs column ``PSI_ERR_OBS``), saturated."""

    def __init__(self, gain: float = 4.0) -> None:
        self.gain = gain

    def act(self, obs: NDArray[np.floating]) -> NDArray[np.float32]:
        """One action per observation row (the goal tasks' observation layout)."""
        return np.clip(self.gain * np.asarray(obs)[:, PSI_ERR_OBS, None], -1.0, 1.0).astype(np.float32)


class RudderThenPolicy:
    """Row ``i`` holds ``rudders[i]`` for its first ``steps[i]`` steps, then follows ``policy``."""

    def __init__(self, rudders: NDArray[np.floating], steps: NDArray[np.integer], policy: Policy) -> None:
        self.rudders = np.asarray(rudders, np.float32)[:, None]
        self.steps = np.asarray(steps)
        self.policy = policy
        self.step = 0

    def act(self, obs: NDArray[np.floating]) -> NDArray[np.float32]:
        """One action per observation row (row order as given to the constructor)."""
        action = self.policy.act(obs)
        self.step += 1
        return np.where((self.step <= self.steps)[:, None], self.rudders, action).astype(np.float32)
