"""The thesis' multi-objective variant end to end in one process: docking's reward vector is stored per
objective, and the learner has one critic head per objective combined by the env's weights."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from actors.chunker import TransitionChunker
from actors.loop import ActingLoop
from actors.noise import ActionNoise, NoiseConfig
from actors.policy import LocalPolicy
from distributed.config import TaskConfig
from distributed.env_spec import env_spec, spec_of
from distributed.replay import Table
from distributed.replay_config import ReplayConfig
from envs.factory import make_vector_env
from learner.ddpg import DDPGLearner
from tests.distributed.helpers import make_batch

DOCKING = {
    "env": {"id": "tether/Ship-Docking-v0"},
    "agent": {"multi_objective": True, "actor_hidden": [16], "critic_hidden": [16, 16]},
}


def test_reward_vector_flows_from_env_to_critic_heads():
    task = TaskConfig.model_validate(DOCKING)
    env = make_vector_env(task.env.id, 4)
    spec = spec_of(env, task)
    k = spec.reward_dim
    assert k == len(env.task.objective_names) >= 2
    rng = np.random.default_rng(0)
    chunker = TransitionChunker(
        4,
        spec.obs_dim,
        spec.act_dim,
        gamma=0.9,
        n_step=2,
        chunk_size=8,
        source="sim",
        actor_id="a",
        reward_dim=k,
    )
    policy = LocalPolicy(spec.obs_dim, spec.act_dim, (16,))
    loop = ActingLoop(
        env,
        policy,
        ActionNoise(NoiseConfig(), 4, spec.act_dim, rng),
        chunker,
        warmup_steps=0,
        rng=rng,
        reward_vector=True,
    )
    loop.reset(seed=0)
    table = Table(spec.obs_dim, spec.act_dim, ReplayConfig(min_size=1), reward_dim=k)
    for _ in range(20):
        for batch in loop.step():
            assert batch.reward.shape == (len(batch), k)
            table.insert(batch)
    sample = table.sample(32, rng)
    assert sample.reward.shape == (32, k)
    learner = DDPGLearner(spec.obs_dim, spec.act_dim, task.agent, reward_weights=spec.reward_weights)
    assert learner.critics[0](*_zeros(spec)).shape[-1] == k
    result = learner.update(sample)
    assert np.isfinite(result.critic_loss) and result.td_abs.shape == (32,)


def _zeros(spec):
    return torch.zeros(1, spec.obs_dim), torch.zeros(1, spec.act_dim)


def test_scalar_table_refuses_a_reward_vector():
    task = TaskConfig.model_validate(DOCKING)
    spec = env_spec(task)
    table = Table(spec.obs_dim, spec.act_dim, ReplayConfig(min_size=1))
    batch = make_batch(3, obs_dim=spec.obs_dim, act_dim=spec.act_dim)
    with pytest.raises(ValueError, match="reward has shape"):
        table.insert(dataclasses.replace(batch, reward=np.zeros((3, spec.reward_dim), np.float32)))


def test_multi_objective_needs_an_env_with_objectives():
    task = TaskConfig.model_validate({"env": {"id": "Pendulum-v1"}, "agent": {"multi_objective": True}})
    with pytest.raises(ValueError, match="reports no reward objectives"):
        env_spec(task)
