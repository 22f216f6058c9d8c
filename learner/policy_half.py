"""The actor's half of a split learner (PQL, Li et al. ICML 2023): actor steps in a process of their own,
against critics the learner loop sends (``distributed/split_learner.py`` runs it as a Ray actor)."""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from numpy.typing import NDArray

from learner.config import AgentConfig
from learner.ddpg import DDPGLearner


class PolicyHalf:
    """The actor's half of a split learner: actor steps on the observations the critic's half sends,
    against the newest critics it was sent."""

    def __init__(
        self,
        obs_dim: int,
        act_dim: int,
        agent: AgentConfig,
        reward_weights: list[float],
        state: dict[str, Any],
        threads: int,
    ) -> None:
        torch.set_num_threads(threads)
        self.learner = DDPGLearner(obs_dim, act_dim, agent, reward_weights=reward_weights)
        self.learner.load_state_dict(state)
        self.taken = 0

    def take_steps(
        self, obs: NDArray[np.float32], critics: NDArray[np.float32]
    ) -> tuple[float, NDArray[np.float32]]:
        """Take ``critics`` (their ``flat_weights``), then one actor step per batch of ``obs``
        ``(k, B, obs_dim)``; the last step's loss and the actor's ``flat_weights``."""
        self.learner.load_flat_weights("critics", critics)
        loss = float("nan")
        for batch in obs:
            loss = self.learner.actor_update(batch)
            self.taken += 1
        return loss, self.learner.flat_weights("actor")

    def state(self) -> tuple[int, dict[str, Any]]:
        """Steps taken, with the actor and its optimiser."""
        return self.taken, self.learner.parts_state("actor", "actor_opt")
