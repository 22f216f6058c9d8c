"""Evaluation as a Ray task, so the learner loop never waits for it."""

from __future__ import annotations

import math

import ray
import torch

from actors.evaluate import EvalResult, evaluate
from actors.policy import LocalPolicy
from distributed.config import TaskConfig
from envs.factory import make_vector_env
from learner.batch import PolicyWeights


def evaluate_weights(task: TaskConfig, weights: PolicyWeights, episodes: int, seed: int) -> EvalResult:
    """Noise-free episodes of ``weights`` on ``task``'s env."""
    torch.set_num_threads(1)
    env = make_vector_env(task.env.id, 1, **task.env.kwargs)
    policy = LocalPolicy(
        env.single_observation_space.shape[0], env.single_action_space.shape[0], task.agent.actor_hidden
    )
    env.close()
    policy.load(weights)
    return evaluate(task.env.id, policy, episodes=episodes, seed=seed, env_kwargs=task.env.kwargs)


def selection_key(result: EvalResult, best_by: str) -> tuple[float, ...]:
    """What ``RUN_DIR/best`` maximises for ``run.best_by``: the mean return, or the success or survival
    rate with ties broken by the mean return (compare keys with ``>``)."""
    if best_by == "return":
        return (result.mean_return,)
    rate = result.success_rate if best_by == "success" else result.survival_rate
    return (-math.inf if rate is None else rate, result.mean_return)


evaluate_remote = ray.remote(num_cpus=0, max_retries=0)(evaluate_weights)
