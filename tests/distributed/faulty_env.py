"""``FaultyPendulum-v0``: Pendulum-v1 whose step raises once per process, to test actor recovery."""

from __future__ import annotations

import gymnasium as gym
from gymnasium.envs.classic_control.pendulum import PendulumEnv

FAIL_AT_STEP = 400


class FaultyPendulum(PendulumEnv):
    """Raises ``RuntimeError`` once per process, at an instance's ``FAIL_AT_STEP``-th step.

    Evaluation envs live for 200 steps and so never fail; training envs live across episodes.
    """

    failed_in_process = False

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.steps = 0

    def step(self, u):
        """Pendulum's step, except once."""
        self.steps += 1
        if self.steps == FAIL_AT_STEP and not FaultyPendulum.failed_in_process:
            FaultyPendulum.failed_in_process = True
            raise RuntimeError("injected env failure")
        return super().step(u)


if "FaultyPendulum-v0" not in gym.registry:
    gym.register("FaultyPendulum-v0", entry_point=FaultyPendulum, max_episode_steps=200)
