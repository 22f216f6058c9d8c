"""Load a run checkpoint's policy and evaluate it without Ray."""

from __future__ import annotations

from pathlib import Path

from actors.evaluate import EvalResult, evaluate
from actors.policy import LocalPolicy
from distributed.checkpoints import load_run_checkpoint
from distributed.config import ExperimentConfig
from learner.batch import PolicyWeights
from learner.checkpoint import CheckpointError


def load_policy(checkpoint: Path, task: str | None = None) -> tuple[LocalPolicy, ExperimentConfig, str]:
    """The deterministic policy of ``task`` (default: the first) in ``checkpoint``, its config and name."""
    states, meta = load_run_checkpoint(checkpoint)
    cfg = ExperimentConfig.model_validate(meta["config"])
    tasks = {t.task_name: t for t in cfg.all_tasks()}
    name = task or next(iter(tasks))
    if name not in tasks:
        raise CheckpointError(f"{checkpoint}: no task {name!r}; it has {sorted(tasks)}")
    info = meta["tasks"][name]
    policy = LocalPolicy(info["obs_dim"], info["act_dim"], tasks[name].agent.actor_hidden)
    params = {k: v.numpy() for k, v in states[name]["actor"].items()}
    policy.load(PolicyWeights(int(info["version"]), params))
    return policy, cfg, name


def evaluate_checkpoint(
    checkpoint: Path, *, episodes: int, seed: int, task: str | None = None
) -> tuple[EvalResult, str]:
    """Outcomes of ``episodes`` noise-free episodes and the env id."""
    policy, cfg, name = load_policy(checkpoint, task)
    tc = next(t for t in cfg.all_tasks() if t.task_name == name)
    return evaluate(tc.env.id, policy, episodes=episodes, seed=seed, env_kwargs=tc.env.kwargs), tc.env.id
