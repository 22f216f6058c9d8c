"""The fast update: compiled (``agent.compile``) it computes what the eager one does, for DDPG and TD3;
its fused Adam takes over the optimiser state of a checkpoint written before it."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from torch._inductor import cpp_builder, exc

from learner.batch import SampleBatch
from learner.config import AgentConfig
from learner.ddpg import DDPGLearner


def _batch(n: int, seed: int) -> SampleBatch:
    rng = np.random.default_rng(seed)
    return SampleBatch(
        obs=rng.standard_normal((n, 3)).astype(np.float32),
        action=rng.uniform(-1, 1, (n, 2)).astype(np.float32),
        reward=rng.standard_normal(n).astype(np.float32),
        next_obs=rng.standard_normal((n, 3)).astype(np.float32),
        terminated=rng.random(n) < 0.3,
        discount=np.full(n, 0.9, np.float32),
        weights=rng.uniform(0.5, 2.0, n).astype(np.float32),
        keys=np.arange(n),
        source_index=np.zeros(n, np.int8),
        policy_version=np.zeros(n, np.int64),
    )


@pytest.mark.slow  # inductor compiles C++: tens of seconds a graph on a cold cache
@pytest.mark.parametrize("algo", ["ddpg", "td3"])
def test_compiled_updates_give_the_eager_weights_and_results(algo: str) -> None:
    cfg = dict(algo=algo, actor_hidden=(16,), critic_hidden=(16, 16), tau=0.1, policy_delay=2)
    eager = DDPGLearner(3, 2, AgentConfig(**cfg), seed=3)
    compiled = DDPGLearner(3, 2, AgentConfig(**cfg, compile=True), seed=3)
    start = [p.detach().clone() for p in eager.actor.parameters()]
    for i in range(4):  # TD3: updates 2 and 4 step the actor and the targets, 1 and 3 only the critics
        batch = _batch(8, seed=i)
        torch.manual_seed(100 + i)  # the same target-smoothing noise for both
        want = eager.update(batch)
        torch.manual_seed(100 + i)
        got = compiled.update(batch)
        assert got.critic_loss == pytest.approx(want.critic_loss, rel=1e-5)
        assert (got.actor_loss is None) == (want.actor_loss is None)
        if want.actor_loss is not None:
            assert got.actor_loss == pytest.approx(want.actor_loss, rel=1e-5, abs=1e-7)
        np.testing.assert_allclose(got.td_abs, want.td_abs, rtol=1e-5, atol=1e-6)
    want_state, got_state = eager.state_dict(), compiled.state_dict()
    for net in ("actor", "critics", "actor_target", "critics_target"):
        for name, value in want_state[net].items():
            torch.testing.assert_close(got_state[net][name], value, rtol=1e-5, atol=1e-6, msg=f"{net}.{name}")
    # the actor did step: the comparison is not of two untouched nets
    assert any(not torch.equal(p, p0) for p, p0 in zip(eager.actor.parameters(), start, strict=True))


def test_compile_without_a_cpp_compiler_is_refused_at_once_on_one_line(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    def no_compiler() -> str:
        raise exc.InvalidCxxCompiler

    monkeypatch.setattr(cpp_builder, "get_cpp_compiler", no_compiler)
    with pytest.raises(ValueError, match=r"^agent\.compile: .*needs a C\+\+ compiler.*agent\.compile=false$"):
        DDPGLearner(3, 2, AgentConfig(compile=True))
    assert DDPGLearner(3, 2, AgentConfig()).updates == 0  # the eager learner needs none


def test_a_checkpoint_of_the_unfused_adam_loads_into_the_fused_one_and_trains() -> None:
    cfg = AgentConfig(actor_hidden=(8,), critic_hidden=(8, 8))
    old = DDPGLearner(3, 2, cfg)
    old.actor_opt = torch.optim.Adam(old.actor.parameters(), lr=cfg.actor_lr)  # as before the fused step
    old.critic_opt = torch.optim.Adam(old.critics.parameters(), lr=cfg.critic_lr)
    old.update(_batch(8, seed=0))
    state = old.state_dict()
    assert state["critic_opt"]["param_groups"][0]["fused"] is None
    new = DDPGLearner(3, 2, cfg)
    new.load_state_dict(state)
    assert [g["fused"] for g in (*new.actor_opt.param_groups, *new.critic_opt.param_groups)] == [True, True]
    steps = [new.critic_opt.state[p]["step"].item() for p in new.critics.parameters()]
    new.update(_batch(8, seed=1))
    assert [new.critic_opt.state[p]["step"].item() for p in new.critics.parameters()] == [
        s + 1 for s in steps
    ]


def test_both_adams_are_fused_and_the_losses_compiled_only_when_asked() -> None:
    eager = DDPGLearner(3, 2, AgentConfig(actor_hidden=(8,), critic_hidden=(8, 8)))
    groups = (*eager.actor_opt.param_groups, *eager.critic_opt.param_groups)
    assert [g["fused"] for g in groups] == [True, True]
    # compile off (the default): the plain methods run, nothing is traced or compiled
    assert eager._critic_loss_fn == eager._critic_loss and eager._actor_loss_fn == eager._actor_loss
    compiled = DDPGLearner(3, 2, AgentConfig(actor_hidden=(8,), critic_hidden=(8, 8), compile=True))
    assert compiled._critic_loss_fn != compiled._critic_loss  # wrapped (it compiles at the first call)
    assert compiled._actor_loss_fn != compiled._actor_loss
