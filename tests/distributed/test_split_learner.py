"""The PQL split on a real local Ray: the policy half takes every actor step the critic half owes, the
actor and its optimiser come home at a sync, a NaN stops the run, a killed half is started again from the
last exchange, and a training run with ``learner.split`` checkpoints every step it took."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np
import pytest
import torch

from deploy.config_loader import load_config
from distributed.checkpoints import load_run_checkpoint
from distributed.run import Trainer
from distributed.split_learner import MAX_IN_FLIGHT, SplitPolicySteps
from learner.config import AgentConfig
from learner.ddpg import DDPGLearner
from tests.learner.test_fast_update import _batch

pytestmark = [pytest.mark.ray]
AGENT = AgentConfig(actor_hidden=(16,), critic_hidden=(16, 16), tau=0.1, actor_lr=1e-2, critic_lr=1e-2)


def _params(module: torch.nn.Module) -> list[torch.Tensor]:
    return [p.detach().clone() for p in module.parameters()]


@contextmanager
def _split(exchange_every: int) -> Iterator[tuple[DDPGLearner, SplitPolicySteps]]:
    """A critic half and its policy half in a Ray actor, closed afterwards."""
    learner = DDPGLearner(3, 2, AGENT, seed=0)
    steps = SplitPolicySteps(learner, exchange_every, threads=1, timeout_s=60)
    try:
        yield learner, steps
    finally:
        steps.close()


def _drive(learner: DDPGLearner, steps: SplitPolicySteps, batches: range) -> int:
    """Critic updates on ``batches``, each due actor step sent to ``steps``; the steps owed."""
    owed = 0
    for i in batches:
        batch = _batch(8, seed=i)
        if learner.update(batch, actor=False).actor_due:
            owed += 1
            steps.step(batch.obs)
            assert len(steps._in_flight) <= MAX_IN_FLIGHT
    return owed


def test_the_policy_half_takes_every_owed_step_and_the_sync_brings_its_state_home(ray_local):
    with _split(exchange_every=4) as (learner, steps):
        start = _params(learner.actor)
        owed = _drive(learner, steps, range(10))
        steps.sync()  # the last 2 steps were still queued: the sync sends them
        taken, state = ray_local.get(steps.half.state.remote())
        assert owed == steps.sent == steps.taken == taken == 10
        for mine, theirs in zip(learner.actor.state_dict().values(), state["actor"].values(), strict=True):
            assert torch.equal(mine, theirs)
        assert int(learner.actor_opt.state_dict()["state"][0]["step"]) == 10
        assert not all(torch.equal(a, b) for a, b in zip(_params(learner.actor), start, strict=True))
        learner.check_finite()


def test_a_nan_in_the_policy_half_stops_the_loop_with_its_reason(ray_local):
    with _split(exchange_every=2) as (_, steps):
        for _ in range(2):
            steps.step(np.full((8, 3), np.nan, np.float32))
        with pytest.raises(FloatingPointError, match="policy half: actor loss is nan"):
            steps.sync()


def test_a_killed_policy_half_starts_again_from_the_last_exchange(ray_local):
    with _split(exchange_every=2) as (learner, steps):
        _drive(learner, steps, range(4))
        steps.sync()
        exchanged = _params(learner.actor)
        ray_local.kill(steps.half)
        _drive(learner, steps, range(4, 6))  # sent to the dead process: lost
        steps.sync()
        assert steps.restarts == 1
        # nothing half-applied: the learner keeps the actor of the last exchange, finite
        assert all(torch.equal(a, b) for a, b in zip(_params(learner.actor), exchanged, strict=True))
        learner.check_finite()
        owed = _drive(learner, steps, range(6, 10))
        steps.sync()
        assert steps.taken == owed == 4  # the new process took every step sent to it
        assert not all(torch.equal(a, b) for a, b in zip(_params(learner.actor), exchanged, strict=True))


@pytest.mark.slow
def test_a_split_run_checkpoints_every_actor_step_it_took(ray_local, tmp_path):
    overrides = [
        "learner.split=true",
        "learner.exchange_every=3",
        "run.max_env_steps=1200",
        "run.progress_bar=false",
        "actors.num_actors=1",
        "replay.min_size=300",
        "run.eval_every_s=1000",
    ]
    trainer = Trainer(load_config("pendulum", overrides), tmp_path)
    result = trainer.run()
    assert trainer.stop_reason == "reached max_env_steps=1200"
    task = trainer.tasks["Pendulum-v1"]
    assert task.policy_steps is not None and task.policy_steps.restarts == 0
    states, meta = load_run_checkpoint(tmp_path / "checkpoint")
    updates = result["updates"]
    assert updates > 100 and meta["updates"] == updates == int(states["Pendulum-v1"]["updates"])
    # DDPG owes an actor step per update: the checkpoint's actor optimiser took every one of them
    assert int(states["Pendulum-v1"]["actor_opt"]["state"][0]["step"]) == updates == task.policy_steps.taken
    assert all(torch.isfinite(v).all() for v in states["Pendulum-v1"]["actor"].values())
    assert result["tasks"]["Pendulum-v1"]["version"] > 1  # the actors were sent the split's weights
