"""The C51 critic (``agent.critic_atoms``): the projection by hand, its loss, TD3's pick of the twin with
the lower next-state mean, and a learner whose expected value converges to the return it is shown."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import torch
from pydantic import ValidationError

from learner.config import AgentConfig
from learner.ddpg import DDPGLearner
from learner.distributional import cross_entropy, project
from tests.learner.test_fast_update import _batch

ATOMS = torch.arange(5.0)  # 0 1 2 3 4
C51 = dict(actor_hidden=(16,), critic_hidden=(16, 16), critic_atoms=21, v_min=-10.0, v_max=10.0)


def _one_hot(i: int, n: int = 5) -> torch.Tensor:
    return torch.nn.functional.one_hot(torch.tensor([i]), n).float()


def test_a_shifted_atom_between_two_splits_its_mass_by_distance() -> None:
    # z = 2 with all the mass; 0.5 + 0.5 * 2 = 1.5: half to atom 1, half to atom 2
    out = project(_one_hot(2), torch.tensor([0.5]), torch.tensor([0.5]), ATOMS)
    torch.testing.assert_close(out, torch.tensor([[0.0, 0.5, 0.5, 0.0, 0.0]]))
    # 0.25 + 0.5 * 4 = 2.25: three quarters to atom 2, a quarter to atom 3
    out = project(_one_hot(4), torch.tensor([0.25]), torch.tensor([0.5]), ATOMS)
    torch.testing.assert_close(out, torch.tensor([[0.0, 0.0, 0.75, 0.25, 0.0]]))
    # between the last two atoms: 0.5 + 0.75 * 4 = 3.5
    out = project(_one_hot(4), torch.tensor([0.5]), torch.tensor([0.75]), ATOMS)
    torch.testing.assert_close(out, torch.tensor([[0.0, 0.0, 0.0, 0.5, 0.5]]))


def test_a_terminated_row_is_its_reward_and_the_support_clips() -> None:
    probs = torch.tensor([[0.1, 0.2, 0.3, 0.2, 0.2]])
    done = project(probs, torch.tensor([1.0]), torch.tensor([0.0]), ATOMS)  # lands exactly on atom 1
    torch.testing.assert_close(done, _one_hot(1))
    high = project(probs, torch.tensor([10.0]), torch.tensor([0.9]), ATOMS)
    low = project(probs, torch.tensor([-10.0]), torch.tensor([0.9]), ATOMS)
    torch.testing.assert_close(high, _one_hot(4))
    torch.testing.assert_close(low, _one_hot(0))
    top = project(_one_hot(4), torch.tensor([0.0]), torch.tensor([1.0]), ATOMS)  # exactly v_max
    torch.testing.assert_close(top, _one_hot(4))


def test_inside_the_support_the_projection_keeps_mass_and_mean() -> None:
    gen = torch.Generator().manual_seed(0)
    atoms = torch.linspace(-10, 10, 41)
    probs = torch.softmax(torch.randn(64, 41, generator=gen), -1)
    probs[:, :8] = probs[:, -8:] = 0.0  # no mass near the edges: nothing clips below
    probs = probs / probs.sum(-1, keepdim=True)
    reward = torch.rand(64, generator=gen) * 2 - 1
    bootstrap = torch.rand(64, generator=gen) * 0.5 + 0.5
    out = project(probs, reward, bootstrap, atoms)
    torch.testing.assert_close(out.sum(-1), torch.ones(64))
    torch.testing.assert_close(out @ atoms, reward + bootstrap * (probs @ atoms))  # E[r + bZ]
    assert (out >= 0).all()


def test_the_loss_is_the_cross_entropy_of_the_target() -> None:
    logits = torch.tensor([[0.0, 1.0, 2.0]])
    target = torch.tensor([[0.25, 0.25, 0.5]])
    log_p = logits - torch.logsumexp(logits, -1, keepdim=True)
    torch.testing.assert_close(cross_entropy(target, logits), -(target * log_p).sum(-1))


def test_bad_distributional_settings_are_refused_by_name() -> None:
    with pytest.raises(ValidationError, match=r"v_min \(5\) must be below v_max \(5\)"):
        AgentConfig(critic_atoms=51, v_min=5.0, v_max=5.0)
    with pytest.raises(ValidationError, match="a distributional critic has one objective"):
        AgentConfig(critic_atoms=51, multi_objective=True)
    with pytest.raises(ValueError, match="a distributional critic has 1 objective, not 2"):
        DDPGLearner(3, 2, AgentConfig(critic_atoms=51), reward_weights=[0.5, 0.5])
    with pytest.raises(ValidationError, match="critic_atoms"):
        AgentConfig(critic_atoms=1)


def _constant_critic(critic: torch.nn.Module, logits: torch.Tensor) -> None:
    """Make ``critic`` output ``logits`` for every input."""
    with torch.no_grad():
        critic.out.weight.zero_()
        critic.out.bias.copy_(logits)


def test_td3_bootstraps_from_the_twin_whose_next_mean_is_lower() -> None:
    learner = DDPGLearner(3, 2, AgentConfig(**C51, algo="td3", target_noise=0.0), seed=0)
    atoms = learner.atoms
    low, high = torch.full((21,), -30.0), torch.full((21,), -30.0)
    low[12], high[18] = 30.0, 30.0  # twin 0 says 2, twin 1 says 8
    for order in ((low, high), (high, low)):
        _constant_critic(learner.critics_target[0], order[0])
        _constant_critic(learner.critics_target[1], order[1])
        _constant_critic(learner.critics[0], torch.zeros(21))  # uniform: mean 0
        batch = _batch(8, seed=1)
        t = learner._staging.load(batch)
        _, td_abs, mean_q = learner._critic_loss(t, torch.zeros_like(t.action))
        bootstrap = t.discount * (1 - t.terminated)
        y = project(torch.softmax(low, -1).expand(8, 21), t.reward[:, 0], bootstrap, atoms) @ atoms
        torch.testing.assert_close(td_abs, y.abs())  # |0 - y| with y from the lower twin, either order
        assert float(mean_q) == pytest.approx(0.0, abs=1e-5)


def test_the_expected_value_converges_to_the_return_it_is_shown() -> None:
    learner = DDPGLearner(3, 2, AgentConfig(**C51, algo="td3", critic_lr=3e-3), seed=0)
    shown = _batch(64, seed=2)
    batch = replace(shown, reward=np.full(64, 3.0, np.float32), terminated=np.ones(64, bool))
    for _ in range(400):
        result = learner.update(batch)
    assert result.mean_q == pytest.approx(3.0, abs=0.2)  # every row's return is exactly 3
    assert float(result.td_abs.max()) < 0.5
    t = learner._staging.load(batch)
    with torch.no_grad():
        q = (torch.softmax(learner.critics[0](t.obs, learner.actor(t.obs)), -1) @ learner.atoms).mean()
        assert float(learner._actor_loss(t.obs)) == pytest.approx(-float(q), rel=1e-5)  # the atoms' mean
