"""The learner's halves for the PQL split: ``update(actor=False)`` is the critic's half, ``actor_update``
the actor's, and together they take the steps one ``update`` takes; the halves exchange parts by name."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from learner.config import AgentConfig
from learner.ddpg import PARTS, DDPGLearner
from learner.policy_half import PolicyHalf
from tests.learner.test_fast_update import _batch

SMALL = dict(actor_hidden=(16,), critic_hidden=(16, 16), tau=0.1, actor_lr=1e-2, critic_lr=1e-2)


def _params(module: torch.nn.Module) -> list[torch.Tensor]:
    return [p.detach().clone() for p in module.parameters()]


def _same(a: list[torch.Tensor], b: list[torch.Tensor]) -> bool:
    return all(torch.equal(x, y) for x, y in zip(a, b, strict=True))


@pytest.mark.parametrize(
    ("cfg", "due"),
    [
        (dict(algo="ddpg"), [True, True, True, True]),
        (dict(algo="td3", policy_delay=2), [False, True, False, True]),
        (dict(algo="ddpg", critic_warmup_updates=3), [False, False, False, True]),
    ],
)
def test_the_critic_half_says_when_an_actor_step_is_due_and_leaves_the_actor(cfg, due) -> None:
    learner = DDPGLearner(3, 2, AgentConfig(**SMALL, **cfg), seed=1)
    actor, critics = _params(learner.actor), _params(learner.critics)
    targets = _params(learner.critics_target)
    results = [learner.update(_batch(8, seed=i), actor=False) for i in range(4)]
    assert [r.actor_due for r in results] == due
    assert all(r.actor_loss is None for r in results)
    assert _same(_params(learner.actor), actor)  # the actor's step is left to the other half
    assert not _same(_params(learner.critics), critics)
    assert not _same(_params(learner.critics_target), targets)  # the targets keep the actor's schedule
    assert learner.updates == 4


def test_one_learner_reports_the_due_step_it_took() -> None:
    learner = DDPGLearner(3, 2, AgentConfig(**SMALL, algo="td3", policy_delay=2), seed=1)
    results = [learner.update(_batch(8, seed=i)) for i in range(2)]
    assert [r.actor_due for r in results] == [False, True]
    assert results[0].actor_loss is None and results[1].actor_loss is not None


def test_the_two_halves_take_the_actor_step_one_update_takes() -> None:
    agent = AgentConfig(**SMALL, algo="ddpg")
    whole, critic_half = DDPGLearner(3, 2, agent, seed=4), DDPGLearner(3, 2, agent, seed=4)
    policy_half = PolicyHalf(3, 2, agent, [1.0], critic_half.state_dict(), threads=torch.get_num_threads())
    batch = _batch(8, seed=9)
    result = whole.update(batch)
    half = critic_half.update(batch, actor=False)
    loss, actor = policy_half.take_steps(batch.obs[None], critic_half.flat_weights("critics"))
    assert half.actor_due and policy_half.taken == 1
    assert _same(_params(critic_half.critics), _params(whole.critics))
    assert loss == pytest.approx(result.actor_loss, rel=1e-6)
    critic_half.load_flat_weights("actor", actor)
    for mine, theirs in zip(_params(critic_half.actor), _params(whole.actor), strict=True):
        torch.testing.assert_close(mine, theirs)
    assert not _same(_params(critic_half.actor), _params(DDPGLearner(3, 2, agent, seed=4).actor))


def test_the_policy_half_steps_once_per_batch_against_the_critics_it_was_sent() -> None:
    agent = AgentConfig(**SMALL)
    reference = DDPGLearner(3, 2, agent, seed=2)
    for i in range(3):
        reference.update(_batch(8, seed=i), actor=False)  # critics the half has not seen yet
    state = DDPGLearner(3, 2, agent, seed=2).state_dict()
    half = PolicyHalf(3, 2, agent, [1.0], state, threads=torch.get_num_threads())
    obs = np.stack([_batch(8, seed=10 + k).obs for k in range(3)])
    loss, _ = half.take_steps(obs, reference.flat_weights("critics"))
    losses = [reference.actor_update(o) for o in obs]
    assert half.taken == 3
    assert loss == pytest.approx(losses[-1], rel=1e-6)
    taken, state = half.state()
    assert taken == 3 and set(state) == {"actor", "actor_opt"}
    assert int(state["actor_opt"]["state"][0]["step"]) == 3
    for mine, theirs in zip(half.learner.actor.parameters(), reference.actor.parameters(), strict=True):
        torch.testing.assert_close(mine, theirs)


def test_a_non_finite_actor_loss_stops_the_policy_half_before_its_step() -> None:
    learner = DDPGLearner(3, 2, AgentConfig(**SMALL), seed=0)
    before = _params(learner.actor)
    with pytest.raises(FloatingPointError, match="actor loss is nan"):
        learner.actor_update(np.full((8, 3), np.nan, np.float32))
    assert _same(_params(learner.actor), before)


def test_parts_are_exchanged_by_name_and_keep_the_receivers_rates() -> None:
    sender = DDPGLearner(3, 2, AgentConfig(**SMALL), seed=0)
    for i in range(2):
        sender.update(_batch(8, seed=i))
    receiver = DDPGLearner(3, 2, AgentConfig(**{**SMALL, "actor_lr": 5e-4}), seed=1)
    critics_before = _params(receiver.critics)
    receiver.load_parts(sender.parts_state("actor", "actor_opt"))
    assert _same(_params(receiver.actor), _params(sender.actor))
    assert _same(_params(receiver.critics), critics_before)  # only the parts named
    assert receiver.actor_opt.param_groups[0]["lr"] == 5e-4
    assert int(receiver.actor_opt.state_dict()["state"][0]["step"]) == 2
    assert set(sender.parts_state(*PARTS)) == set(PARTS)
    with pytest.raises(KeyError, match=r"no learner part \['critic'\]; the parts are actor, critics"):
        sender.parts_state("critic")
    state = sender.state_dict()
    del state["critics_target"], state["version"]
    with pytest.raises(KeyError, match="learner state has no critics_target, version"):
        receiver.load_state_dict(state)


def test_the_policy_half_takes_float64_observations_as_float32() -> None:
    agent = AgentConfig(**SMALL)
    as_32, as_64 = DDPGLearner(3, 2, agent, seed=5), DDPGLearner(3, 2, agent, seed=5)
    obs = _batch(8, seed=3).obs
    assert as_64.actor_update(obs.astype(np.float64)) == as_32.actor_update(obs)
    assert _same(_params(as_64.actor), _params(as_32.actor))


def test_flat_weights_carry_a_network_whole_and_a_misfit_is_refused() -> None:
    agent = AgentConfig(**SMALL, algo="td3")
    sender, receiver = DDPGLearner(3, 2, agent, seed=0), DDPGLearner(3, 2, agent, seed=1)
    vector = sender.flat_weights("critics")
    size = sum(p.numel() for p in sender.critics.parameters())
    assert vector.dtype == np.float32 and vector.shape == (size,)
    vector.setflags(write=False)  # as Ray hands it over
    receiver.load_flat_weights("critics", vector)
    assert _same(_params(receiver.critics), _params(sender.critics))
    assert not _same(_params(receiver.actor), _params(sender.actor))  # only the network named
    with pytest.raises(ValueError, match=r"actor has \d+ parameters; the vector has shape \(5,\)"):
        receiver.load_flat_weights("actor", np.zeros(5, np.float32))
