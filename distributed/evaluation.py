"""Evaluation as a Ray task, so the learner loop never waits for it."""

from __future__ import annotations

import ray
import torch

from actors.evaluate import evaluate
from actors.policy import LocalPolicy
from distributed.config import TaskConfig
from envs.factory import make_vector_env
from learner.batch import PolicyWeights


def evaluate_weights(task: TaskConfig, weights: PolicyWeights, episodes: int, seed: int) -> list[float]:
    """Noise-free returns of ``weights`` on ``task``'s env."""
    torch.set_num_threads(1)
    env = make_vector_env(task.env.id, 1, **task.env.kwargs)
    policy = LocalPolicy(
        env.single_observation_space.shape[0], env.single_action_space.shape[0], task.agent.actor_hidden
    )
    env.close()
    policy.load(weights)
    return evaluate(task.env.id, policy, episodes=episodes, seed=seed, env_kwargs=task.env.kwargs)


evaluate_remote = ray.remote(num_cpus=0, max_retries=0)(evaluate_weights)
