"""DDPG/TD3 math against hand-computed values."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from learner.batch import SampleBatch
from learner.config import AgentConfig
from learner.ddpg import DDPGLearner, soft_update_, td_target


def _batch(n: int = 4, obs_dim: int = 3, act_dim: int = 2, seed: int = 0, **over) -> SampleBatch:
    rng = np.random.default_rng(seed)
    fields = {
        "obs": rng.standard_normal((n, obs_dim)).astype(np.float32),
        "action": rng.uniform(-1, 1, (n, act_dim)).astype(np.float32),
        "reward": rng.standard_normal(n).astype(np.float32),
        "next_obs": rng.standard_normal((n, obs_dim)).astype(np.float32),
        "terminated": np.array([False, True, False, True][:n]),
        "discount": np.full(n, 0.9, np.float32),
        "weights": np.ones(n, np.float32),
        "keys": np.arange(n),
        "source_index": np.zeros(n, np.int8),
        "policy_version": np.zeros(n, np.int64),
    }
    fields.update(over)
    return SampleBatch(**fields)


def test_td_target_bootstraps_on_truncation_not_on_termination():
    r = torch.tensor([1.0, 1.0])
    next_q = torch.tensor([10.0, 10.0])
    terminated = torch.tensor([0.0, 1.0])  # row 0: truncated (or running), row 1: terminated
    y = td_target(r, torch.tensor([0.99, 0.99]), terminated, next_q)
    assert y.tolist() == pytest.approx([1.0 + 0.99 * 10.0, 1.0])


def test_soft_update_is_polyak_average():
    a, b = torch.nn.Linear(2, 2), torch.nn.Linear(2, 2)
    before = [p.detach().clone() for p in a.parameters()]
    soft_update_(a, b, 0.1)
    for pa, p0, pb in zip(a.parameters(), before, b.parameters(), strict=True):
        torch.testing.assert_close(pa, 0.9 * p0 + 0.1 * pb)
    with pytest.raises(ValueError, match=r"^target has 2 parameters, online 4$"):  # not a silent prefix
        soft_update_(a, torch.nn.Sequential(torch.nn.Linear(2, 2), torch.nn.Linear(2, 2)), 0.1)


def test_targets_are_hard_copies_at_start():
    learner = DDPGLearner(3, 2, AgentConfig(actor_hidden=(8,), critic_hidden=(8, 8)))
    for t, o in zip(learner.actor_target.parameters(), learner.actor.parameters(), strict=True):
        assert torch.equal(t, o) and t.data_ptr() != o.data_ptr()


def test_critic_loss_matches_hand_computed_target():
    cfg = AgentConfig(actor_hidden=(8,), critic_hidden=(8, 8), critic_action_layer=1, tau=0.5)
    learner = DDPGLearner(3, 2, cfg)
    b = _batch()
    with torch.no_grad():
        next_a = learner.actor_target(torch.as_tensor(b.next_obs))
        next_q = learner.critics_target[0](torch.as_tensor(b.next_obs), next_a)[:, 0].numpy()
        q = learner.critics[0](torch.as_tensor(b.obs), torch.as_tensor(b.action))[:, 0].numpy()
    y = b.reward + b.discount * (1.0 - b.terminated) * next_q
    expected_loss = np.mean((q - y) ** 2)
    result = learner.update(b)
    assert result.critic_loss == pytest.approx(expected_loss, rel=1e-5)
    np.testing.assert_allclose(result.td_abs, np.abs(q - y), rtol=1e-5)
    assert result.actor_loss is not None


def test_actor_step_follows_deterministic_policy_gradient():
    cfg = AgentConfig(actor_hidden=(8,), critic_hidden=(8, 8), actor_lr=1e-3, critic_lr=1e-12)
    learner = DDPGLearner(3, 2, cfg)
    b = _batch()
    obs = torch.as_tensor(b.obs)
    q_before = learner.critics[0](obs, learner.actor(obs)).mean().item()
    for _ in range(20):
        learner.update(b)
    q_after = learner.critics[0](obs, learner.actor(obs)).mean().item()
    assert q_after > q_before  # the actor climbs Q; the (frozen) critic barely moved


def test_td3_uses_twin_critics_and_delays_actor():
    cfg = AgentConfig(algo="td3", actor_hidden=(8,), critic_hidden=(8, 8), policy_delay=2)
    learner = DDPGLearner(3, 2, cfg)
    assert len(learner.critics) == 2
    assert learner.update(_batch()).actor_loss is None
    assert learner.update(_batch()).actor_loss is not None


def test_nan_loss_raises_before_the_step():
    learner = DDPGLearner(3, 2, AgentConfig(actor_hidden=(8,), critic_hidden=(8, 8)))
    before = [p.detach().clone() for p in learner.critics.parameters()]
    bad = _batch(reward=np.array([np.nan, 0, 0, 0], np.float32))
    with pytest.raises(FloatingPointError, match="critic loss"):
        learner.update(bad)
    for p, p0 in zip(learner.critics.parameters(), before, strict=True):
        assert torch.equal(p, p0)


def test_publish_refuses_non_finite_weights_and_keeps_version():
    learner = DDPGLearner(3, 2, AgentConfig(actor_hidden=(8,), critic_hidden=(8, 8)))
    assert [learner.publish().version for _ in range(2)] == [1, 2]
    with torch.no_grad():
        next(learner.actor.parameters())[0, 0] = float("inf")
    with pytest.raises(FloatingPointError, match="not finite"):
        learner.publish()
    assert learner.version == 2


def test_state_dict_round_trip_restores_everything():
    cfg = AgentConfig(actor_hidden=(8,), critic_hidden=(8, 8))
    a = DDPGLearner(3, 2, cfg, seed=1)
    for _ in range(3):
        a.update(_batch())
    a.publish()
    b = DDPGLearner(3, 2, cfg, seed=2)
    b.load_state_dict(a.state_dict())
    assert (b.updates, b.version) == (3, 1)
    ra, rb = a.update(_batch(seed=5)), b.update(_batch(seed=5))
    assert ra.critic_loss == pytest.approx(rb.critic_loss, rel=1e-6)


def test_a_loaded_state_trains_at_the_loading_learners_configured_rates():
    a = DDPGLearner(3, 2, AgentConfig(actor_hidden=(8,), critic_hidden=(8, 8)))
    a.update(_batch())
    cfg = AgentConfig(
        actor_hidden=(8,), critic_hidden=(8, 8), actor_lr=1e-5, critic_lr=2e-5, critic_weight_decay=0.01
    )
    b = DDPGLearner(3, 2, cfg)
    b.load_state_dict(a.state_dict())  # as --init-from with a new agent.actor_lr
    assert [g["lr"] for g in b.actor_opt.param_groups] == [1e-5]
    assert [(g["lr"], g["weight_decay"]) for g in b.critic_opt.param_groups] == [(2e-5, 0.01)]
    moments = [
        (sa["exp_avg"], sb["exp_avg"])
        for sa, sb in zip(a.actor_opt.state.values(), b.actor_opt.state.values(), strict=True)
    ]
    assert moments and all(torch.equal(ma, mb) for ma, mb in moments)  # Adam's moments kept


def test_the_actor_waits_out_the_critic_warmup_while_the_critic_and_its_targets_learn():
    cfg = AgentConfig(actor_hidden=(8,), critic_hidden=(8, 8), critic_warmup_updates=2, tau=0.5)
    learner = DDPGLearner(3, 2, cfg)
    actor0 = [p.clone() for p in learner.actor.parameters()]
    target0 = [p.clone() for p in learner.critics_target.parameters()]
    assert [learner.update(_batch(seed=s)).actor_loss for s in range(2)] == [None, None]
    assert all(torch.equal(p, p0) for p, p0 in zip(learner.actor.parameters(), actor0, strict=True))
    assert not all(
        torch.equal(p, p0) for p, p0 in zip(learner.critics_target.parameters(), target0, strict=True)
    )
    assert learner.update(_batch(seed=2)).actor_loss is not None
    assert not all(torch.equal(p, p0) for p, p0 in zip(learner.actor.parameters(), actor0, strict=True))


def test_objective_heads_have_their_own_targets_and_the_actor_climbs_the_weighted_sum():
    weights = [2.0, 0.5]
    cfg = AgentConfig(
        actor_hidden=(8,), critic_hidden=(8, 8), critic_lr=1e-12
    )  # critic ~fixed for the actor step
    learner = DDPGLearner(3, 2, cfg, reward_weights=weights)
    rng = np.random.default_rng(0)
    b = _batch(reward=rng.standard_normal((4, 2)).astype(np.float32))
    with torch.no_grad():
        obs, nobs, act = (torch.as_tensor(x) for x in (b.obs, b.next_obs, b.action))
        next_q = learner.critics_target[0](nobs, learner.actor_target(nobs)).numpy()
        q = learner.critics[0](obs, act).numpy()
        q_pi = learner.critics[0](obs, learner.actor(obs)).numpy()
    assert q.shape == (4, 2)
    y = b.reward + (b.discount * (1.0 - b.terminated))[:, None] * next_q  # one TD target per objective
    result = learner.update(b)
    assert result.critic_loss == pytest.approx(np.mean(((q - y) ** 2).sum(1)), rel=1e-5)
    assert result.actor_loss == pytest.approx(-np.mean(q_pi @ np.array(weights)), rel=1e-4)
    np.testing.assert_allclose(result.td_abs, np.abs((q - y) @ np.array(weights)), rtol=1e-5)


def _flat(params) -> torch.Tensor:
    return torch.cat([p.detach().reshape(-1) for p in params])


def test_the_default_seed_is_zero():
    cfg = AgentConfig(actor_hidden=(8,), critic_hidden=(8, 8))
    default, zero, one = (
        _flat(DDPGLearner(3, 2, cfg, **s).actor.parameters()) for s in ({}, {"seed": 0}, {"seed": 1})
    )
    assert torch.equal(default, zero) and not torch.equal(default, one)


def test_networks_weights_and_batches_live_on_the_configured_device():
    """``meta`` stands in for a GPU on a CPU-only machine: its tensors hold no data but know their device."""
    learner = DDPGLearner(
        3, 2, AgentConfig(algo="td3", actor_hidden=(8,), critic_hidden=(8, 8), device="meta")
    )
    nets = (learner.actor, learner.critics, learner.actor_target, learner.critics_target)
    assert {p.device.type for net in nets for p in net.parameters()} == {"meta"}
    assert learner.reward_weights.device.type == "meta"
    staged = learner._staging.load(_batch())
    assert {getattr(staged, f).device.type for f in vars(staged)} == {"meta"}


def test_integer_objective_weights_act_as_their_floats():
    cfg = AgentConfig(actor_hidden=(8,), critic_hidden=(8, 8))
    b = _batch(reward=np.random.default_rng(1).standard_normal((4, 2)).astype(np.float32))
    as_int, as_float = (DDPGLearner(3, 2, cfg, reward_weights=w).update(b) for w in ([2, 1], [2.0, 1.0]))
    assert as_int.critic_loss == as_float.critic_loss and as_int.actor_loss == as_float.actor_loss


def test_every_critic_takes_the_action_at_the_configured_layer():
    for layer in (0, 1):
        cfg = AgentConfig(algo="td3", actor_hidden=(8,), critic_hidden=(8, 8), critic_action_layer=layer)
        learner = DDPGLearner(3, 2, cfg)
        critics = (*learner.critics, *learner.critics_target)
        assert [c.action_layer for c in critics] == [layer] * 4
        assert [c.layers[layer].in_features for c in critics] == [(3 if layer == 0 else 8) + 2] * 4


def test_the_first_adam_step_moves_each_weight_by_at_most_its_learning_rate():
    """Adam's first step is ``lr * g / (|g| + eps)``: ``lr`` for every weight with a non-tiny gradient."""
    cfg = AgentConfig(actor_hidden=(8,), critic_hidden=(8, 8), actor_lr=2e-5, critic_lr=3e-4)
    learner = DDPGLearner(3, 2, cfg)
    actor0, critic0 = _flat(learner.actor.parameters()), _flat(learner.critics.parameters())
    learner.update(_batch())
    for after, before, lr in ((learner.actor, actor0, 2e-5), (learner.critics, critic0, 3e-4)):
        step = (_flat(after.parameters()) - before).abs()
        assert step.max().item() == pytest.approx(lr, rel=1e-2) and (step <= lr * 1.01).all()  # float32 ulps


def test_critic_weight_decay_pulls_every_weight_towards_zero():
    """With a decay that dwarfs the TD gradient, Adam's first step is ``-lr * sign(theta)`` per weight."""
    cfg = AgentConfig(actor_hidden=(8,), critic_hidden=(8, 8), critic_lr=1e-4, critic_weight_decay=1e6)
    learner = DDPGLearner(3, 2, cfg)
    before = _flat(learner.critics.parameters())
    learner.update(_batch())
    big = before.abs() > 1e-2
    assert big.sum() > 50
    torch.testing.assert_close(
        _flat(learner.critics.parameters())[big], before[big] - 1e-4 * before[big].sign()
    )


def _grad_norm(module: torch.nn.Module) -> float:
    return torch.linalg.vector_norm(torch.cat([p.grad.reshape(-1) for p in module.parameters()])).item()


def test_gradients_are_clipped_to_the_configured_norm_per_network():
    def run(clip: float | None) -> tuple[float, float]:
        cfg = AgentConfig(
            actor_hidden=(8,), critic_hidden=(8, 8), critic_warmup_updates=1, grad_clip_norm=clip
        )
        learner = DDPGLearner(3, 2, cfg)
        learner.update(_batch())  # critic only (warm-up)
        critic = _grad_norm(learner.critics)
        learner.update(_batch())
        return critic, _grad_norm(learner.actor)

    assert min(run(None)) > 1e-2  # unclipped, both norms are well above the limit
    assert run(1e-3) == pytest.approx((1e-3, 1e-3), rel=1e-3)


def test_a_non_finite_actor_loss_raises_naming_the_actor_before_its_step():
    learner = DDPGLearner(3, 2, AgentConfig(actor_hidden=(8,), critic_hidden=(8, 8)))
    with torch.no_grad():
        learner.actor.net[0].weight[0, 0] = float("nan")  # the target actor, a copy, stays finite
    before = _flat(learner.actor.parameters())
    with pytest.raises(FloatingPointError, match="actor loss is nan"):
        learner.update(_batch())
    torch.testing.assert_close(_flat(learner.actor.parameters()), before, equal_nan=True)


def test_check_finite_names_the_first_diverged_parameter():
    learner = DDPGLearner(3, 2, AgentConfig(algo="td3", actor_hidden=(8,), critic_hidden=(8, 8)))
    learner.update(_batch())
    learner.check_finite()  # all finite: no error
    with torch.no_grad():
        learner.critics[1].out.bias[0] = float("inf")
    with pytest.raises(
        FloatingPointError, match=r"^critic parameter '1\.out\.bias' is not finite at update 1$"
    ):
        learner.check_finite()
    with torch.no_grad():
        learner.actor.net[0].weight[2, 1] = float("nan")
    with pytest.raises(FloatingPointError, match=r"^actor parameter 'net\.0\.weight' is not finite"):
        learner.check_finite()
