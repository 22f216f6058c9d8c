"""What the replay, the learner and a checkpoint must know about a task's env: its sizes, reward
objectives and the kwargs that rebuild it."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from distributed.config import TaskConfig
from envs.batched import pinned_kwargs
from envs.factory import BoxVectorEnv, make_vector_env


@dataclass(frozen=True)
class EnvSpec:
    """Sizes of one task; ``reward_weights`` is set when the learner has one critic head per objective;
    ``reports_success``: the env's step info carries a ``success`` flag (the ship goals do);
    ``pinned_kwargs``: the kwargs that rebuild the env as it was built, defaults resolved (tether envs)."""

    obs_dim: int
    act_dim: int
    reward_weights: tuple[float, ...] | None = None
    reports_success: bool = False
    pinned_kwargs: dict[str, Any] | None = None

    @property
    def reward_dim(self) -> int:
        """0 for a scalar reward, else the number of objectives."""
        return 0 if self.reward_weights is None else len(self.reward_weights)

    def table(self) -> tuple[int, ...]:
        """The replay table spec: ``(obs_dim, act_dim, reward_dim)``."""
        return (self.obs_dim, self.act_dim, self.reward_dim)


def spec_of(env: BoxVectorEnv, task: TaskConfig) -> EnvSpec:
    """Read the spec off a built env; ``multi_objective`` needs an env that exposes objective weights."""
    weights = None
    if task.agent.multi_objective:
        inner = getattr(env, "task", None)
        if inner is None or not hasattr(inner, "objective_weights"):
            raise ValueError(f"agent.multi_objective: {task.env.id} reports no reward objectives")
        weights = tuple(float(w) for w in inner.objective_weights)
    return EnvSpec(env.single_observation_space.shape[0], env.single_action_space.shape[0], weights)


def env_spec(task: TaskConfig) -> EnvSpec:
    """Build one copy of ``task``'s env just to read its spec, stepping it once to see its info keys."""
    env = make_vector_env(task.env.id, 1, **task.env.kwargs)
    try:
        spec = spec_of(env, task)
        env.reset(seed=0)
        _, _, _, _, info = env.step(np.zeros((1, spec.act_dim), env.single_action_space.dtype))
        return replace(spec, reports_success="success" in info, pinned_kwargs=pinned_kwargs(env))
    finally:
        env.close()
