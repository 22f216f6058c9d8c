"""The SB3 DDPG baseline's glue: the action size it reads and its policy in the ``act`` shape of ours."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")  # the optional ``bench`` extra

from deploy.bench.common import pendulum_config
from deploy.bench.sb3_ddpg import _NormalisedPolicy, box_act_dim, make_model, zoo_model


def test_box_act_dim_reads_a_box_and_refuses_a_discrete_action_space():
    assert box_act_dim(gym.make("Pendulum-v1")) == 1
    with pytest.raises(TypeError, match="need a Box action space"):
        box_act_dim(gym.make("CartPole-v1"))


def test_the_normalised_policy_is_the_models_deterministic_action_rescaled_from_pendulums_box():
    model = make_model(pendulum_config())
    obs = np.random.default_rng(0).uniform(-1.0, 1.0, (5, 3)).astype(np.float32)
    actions = _NormalisedPolicy(model).act(obs)
    torque, _ = model.predict(obs, deterministic=True)  # in Pendulum's [-2, 2] N m
    assert actions.shape == (5, 1) and np.abs(torque).max() > 0
    assert np.allclose(actions, torque / 2.0, atol=1e-6)


def test_the_zoo_recipe_is_rl_zoos_tuned_pendulum_ddpg_seeded_by_the_run():
    model = zoo_model(pendulum_config("run.seed=3"))
    assert (model.gamma, model.learning_rate, model.buffer_size, model.learning_starts) == (
        0.98,
        1e-3,
        200_000,
        10_000,
    )
    assert (model.train_freq.frequency, model.train_freq.unit.value, model.gradient_steps) == (
        1,
        "episode",
        -1,
    )
    assert model.action_noise._sigma.tolist() == [0.1] and model.seed == 3
    layers = [m.out_features for m in model.actor.mu if hasattr(m, "out_features")]
    assert layers == [400, 300, 1]
