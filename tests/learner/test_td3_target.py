"""TD3's target and the PER-weighted critic loss, against numbers worked out by hand.

The networks get set weights: each critic is linear in its inputs (``Q = c . [s, a]``, its ReLU kept on
by a large bias) and the target actor outputs a constant action, so every expected value below is plain
arithmetic on the batch, the (monkeypatched, fixed) target noise and the coefficients.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from learner.batch import SampleBatch
from learner.config import AgentConfig
from learner.ddpg import DDPGLearner
from learner.networks import PolicyNet, QNet

MU = np.array([0.8, -0.7])  # the target actor's action, whatever the observation
Z = np.array([[3.0, 0.5], [-4.0, -2.0], [0.5, 10.0], [-1.0, -1.0]])  # the standard-normal draws
# Q = c_s * s + c_a0 * a0 + c_a1 * a1: two target twins, two online critics
TARGET_C = np.array([[0.3, 1.0, 0.5], [-0.2, 1.5, 1.0]])
ONLINE_C = np.array([[0.1, 2.0, -1.0], [0.4, -0.5, 0.7]])
OBS = np.array([[0.5], [-0.4], [0.9], [-1.0]])
NEXT_OBS = np.array([[-0.3], [0.8], [0.1], [0.6]])
ACTION = np.array([[0.2, -0.6], [-0.9, 0.4], [0.7, 0.7], [0.0, -1.0]])
REWARD = np.array([1.0, -0.5, 0.25, 2.0])
TERMINATED = np.array([False, False, False, True])  # rows 0..2 bootstrap: running or truncated
DISCOUNT = np.array([0.9**3, 0.9, 0.9**3, 0.9**2])  # n-step windows of 3, 1, 3 and 2 steps (gamma 0.9)
IS_WEIGHTS = np.array([0.5, 2.0, 1.0, 0.25])
CFG = dict(
    actor_hidden=(1,),
    critic_hidden=(2,),
    critic_action_layer=0,
    gamma=0.99,  # the batch's discount (gamma^n of each window) is what counts, not this
    target_noise=0.2,
    target_noise_clip=0.5,
    critic_lr=1e-12,  # the critic stays put for the actor's step
    policy_delay=3,
)


def _set_linear_critic(critic: QNet, c: np.ndarray) -> None:
    with torch.no_grad():
        layer = critic.layers[0]
        layer.weight.zero_()
        layer.weight[0] = torch.as_tensor(c, dtype=torch.float32)
        layer.bias[:] = torch.tensor([10.0, 0.0])  # unit 0 stays in ReLU's linear range; unit 1 is 0
        critic.out.weight[:] = torch.tensor([[1.0, 0.0]])
        critic.out.bias[:] = -10.0


def _set_constant_actor(actor: PolicyNet, action: np.ndarray) -> None:
    with torch.no_grad():
        for p in actor.parameters():
            p.zero_()
        actor.net[-2].bias[:] = torch.as_tensor(np.arctanh(action), dtype=torch.float32)


def _learner(algo: str, **over: object) -> DDPGLearner:
    learner = DDPGLearner(1, 2, AgentConfig(algo=algo, **{**CFG, **over}))
    _set_constant_actor(learner.actor_target, MU)
    for critic, c in zip(learner.critics_target, TARGET_C, strict=False):
        _set_linear_critic(critic, c)
    for critic, c in zip(learner.critics, ONLINE_C, strict=False):
        _set_linear_critic(critic, c)
    return learner


def _batch(weights: np.ndarray = IS_WEIGHTS) -> SampleBatch:
    f32 = np.float32
    return SampleBatch(
        obs=OBS.astype(f32),
        action=ACTION.astype(f32),
        reward=REWARD.astype(f32),
        next_obs=NEXT_OBS.astype(f32),
        terminated=TERMINATED,
        discount=DISCOUNT.astype(f32),
        weights=weights.astype(f32),
        keys=np.arange(4),
        source_index=np.zeros(4, np.int8),
        policy_version=np.zeros(4, np.int64),
    )


def _q(c: np.ndarray, obs: np.ndarray, act: np.ndarray) -> np.ndarray:
    return c[0] * obs[:, 0] + c[1] * act[:, 0] + c[2] * act[:, 1]


@pytest.fixture
def fixed_noise(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """``torch.randn_like`` returns ``Z``; the list counts the draws."""
    draws: list[int] = []

    def randn_like(x: torch.Tensor) -> torch.Tensor:
        draws.append(1)
        assert x.shape == Z.shape
        return torch.as_tensor(Z, dtype=x.dtype)

    monkeypatch.setattr(torch, "randn_like", randn_like)
    return draws


def test_the_hand_worked_numbers() -> None:
    """The arithmetic the TD3 test below relies on, spelled out: every clamp is exercised on both sides."""
    smoothed = np.clip(MU + np.clip(0.2 * Z, -0.5, 0.5), -1.0, 1.0)
    np.testing.assert_allclose(smoothed, [[1.0, -0.6], [0.3, -1.0], [0.9, -0.2], [0.6, -0.9]])
    # bootstrapping rows: row 0's 1.3 clamped to 1; row 1's -0.8 noise clipped to -0.5 and -1.1 clamped
    # to -1; row 2's +2.0 noise clipped to +0.5 (row 3 terminates: its target ignores the next action)
    q1, q2 = (_q(c, NEXT_OBS, smoothed) for c in TARGET_C)
    assert (q1 < q2).tolist() == [True, False, True, False]  # the twin minimum picks each critic twice


def test_td3_target_is_the_twin_minimum_at_the_clipped_smoothed_action(fixed_noise: list[int]) -> None:
    learner = _learner("td3")
    result = learner.update(_batch())
    assert len(fixed_noise) == 1
    noise = np.clip(0.2 * Z, -0.5, 0.5)
    next_act = np.clip(MU + noise, -1.0, 1.0)
    next_q = np.minimum(*(_q(c, NEXT_OBS, next_act) for c in TARGET_C))
    y = REWARD + DISCOUNT * (1.0 - TERMINATED) * next_q
    q = [_q(c, OBS, ACTION) for c in ONLINE_C]
    expected = sum(np.mean(IS_WEIGHTS * (qc - y) ** 2) for qc in q)  # both critics, PER-weighted
    assert result.critic_loss == pytest.approx(expected, rel=1e-5)
    np.testing.assert_allclose(result.td_abs, np.abs(q[0] - y), rtol=1e-5)  # priorities: unweighted
    assert result.td_abs.dtype == np.float32
    assert result.mean_q == pytest.approx(q[0].mean(), rel=1e-5)


def test_ddpg_target_is_the_one_critic_at_the_unsmoothed_action(fixed_noise: list[int]) -> None:
    learner = _learner("ddpg")
    assert len(learner.critics) == 1
    result = learner.update(_batch())
    assert fixed_noise == []  # no target policy smoothing
    next_q = _q(TARGET_C[0], NEXT_OBS, np.tile(MU, (4, 1)))
    y = REWARD + DISCOUNT * (1.0 - TERMINATED) * next_q
    q = _q(ONLINE_C[0], OBS, ACTION)
    assert result.critic_loss == pytest.approx(np.mean(IS_WEIGHTS * (q - y) ** 2), rel=1e-5)
    np.testing.assert_allclose(result.td_abs, np.abs(q - y), rtol=1e-5)


def test_importance_weights_scale_each_samples_squared_error(fixed_noise: list[int]) -> None:
    """Doubling one sample's weight adds exactly its squared error once more to the loss."""
    base = _learner("ddpg").update(_batch(np.ones(4))).critic_loss
    w = np.array([1.0, 3.0, 1.0, 1.0])
    heavier = _learner("ddpg").update(_batch(w)).critic_loss
    q = _q(ONLINE_C[0], OBS, ACTION)
    y = REWARD + DISCOUNT * (1.0 - TERMINATED) * _q(TARGET_C[0], NEXT_OBS, np.tile(MU, (4, 1)))
    assert heavier - base == pytest.approx(2.0 * (q[1] - y[1]) ** 2 / 4, rel=1e-5)
    assert heavier != pytest.approx(base)


def _params(module: torch.nn.Module) -> list[torch.Tensor]:
    return [p.detach().clone() for p in module.parameters()]


def _same(module: torch.nn.Module, before: list[torch.Tensor]) -> bool:
    return all(torch.equal(p, p0) for p, p0 in zip(module.parameters(), before, strict=True))


def test_td3_delays_the_actor_and_the_targets_ddpg_does_not(fixed_noise: list[int]) -> None:
    td3 = _learner("td3", tau=0.5)  # policy_delay=3
    actor0, targets0 = _params(td3.actor_target), _params(td3.critics_target)
    for _ in range(2):
        assert td3.update(_batch()).actor_loss is None
    assert _same(td3.actor_target, actor0) and _same(td3.critics_target, targets0)
    obs = torch.as_tensor(OBS, dtype=torch.float32)
    with torch.no_grad():
        q1_pi = td3.critics[0](obs, td3.actor(obs))[:, 0].numpy()  # the actor climbs critic 1 only
    assert td3.update(_batch()).actor_loss == pytest.approx(-q1_pi.mean(), rel=1e-4)
    assert not _same(td3.actor_target, actor0) and not _same(td3.critics_target, targets0)

    ddpg = _learner("ddpg", tau=0.5)  # policy_delay is TD3's alone
    actor0 = _params(ddpg.actor_target)
    assert ddpg.update(_batch()).actor_loss is not None
    assert not _same(ddpg.actor_target, actor0)
