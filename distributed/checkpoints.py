"""A run's checkpoint: every task's learner state (tensors) plus JSON metadata, written atomically."""

from __future__ import annotations

import copy
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from actors.policy import LocalPolicy
from distributed.config import ExperimentConfig
from envs.documents import format_validation_error
from envs.factory import make_vector_env
from learner.batch import PolicyWeights
from learner.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from learner.ddpg import DDPGLearner


@dataclass(frozen=True)
class LearnerSnapshot:
    """Every task's learner state, deep-copied, and the run's counters at one moment: what a checkpoint
    writes. ``best/`` writes the one taken when its evaluation started, so it holds the weights it scored."""

    states: dict[str, dict[str, Any]]
    env_steps: int
    updates: int
    elapsed_s: float


def snapshot_learners(
    learners: dict[str, DDPGLearner], env_steps: int, updates: int, elapsed_s: float
) -> LearnerSnapshot:
    """A :class:`LearnerSnapshot` of ``learners``; ``FloatingPointError`` if one has diverged (a diverged
    learner is never written over a good checkpoint)."""
    for learner in learners.values():
        learner.check_finite()
    states = {name: copy.deepcopy(learner.state_dict()) for name, learner in learners.items()}
    return LearnerSnapshot(states, env_steps, updates, elapsed_s)


def save_run_checkpoint(directory: Path, learners: dict[str, dict[str, Any]], meta: dict[str, Any]) -> None:
    """Write ``learners`` (task -> learner state) and ``meta`` to ``directory`` atomically."""
    save_checkpoint(directory, learners, meta)


def load_run_checkpoint(directory: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """Read a run checkpoint; raises :class:`CheckpointError` naming what is missing or corrupt."""
    states, meta = load_checkpoint(directory)
    for key in ("config", "tasks"):
        if key not in meta:
            raise CheckpointError(f"{Path(directory) / 'meta.json'}: missing key {key!r}")
    missing = [t for t in meta["tasks"] if t not in states]
    if missing:
        raise CheckpointError(f"{directory}: no learner state for task(s) {missing}")
    return states, meta


def load_policy(checkpoint: Path, task: str | None = None) -> tuple[LocalPolicy, ExperimentConfig, str]:
    """The deterministic policy of ``task`` (default: the first) in ``checkpoint``, its config and name.

    Where the checkpoint pinned the task's env (``env_kwargs_pinned``: every default resolved when it
    was written), the config's env kwargs are those, so the policy flies the env it was trained in even
    after a default has changed."""
    states, meta = load_run_checkpoint(checkpoint)
    cfg = ExperimentConfig.model_validate(meta["config"])
    names = [t.task_name for t in cfg.all_tasks()]
    name = task or names[0]
    if name not in names:
        raise CheckpointError(f"{checkpoint}: no task {name!r}; it has {sorted(names)}")
    info = meta["tasks"][name]
    if info.get("env_kwargs_pinned") is not None:
        where = f"{Path(checkpoint) / 'meta.json'}: task {name!r}: env_kwargs_pinned"
        try:
            cfg = _with_env_kwargs(meta["config"], names.index(name), info["env_kwargs_pinned"])
        except ValidationError as e:
            bad = f"{where} is not a valid env kwargs mapping"
            raise CheckpointError(format_validation_error(bad, e)) from None
        _check_builds(cfg.all_tasks()[names.index(name)].env.id, info["env_kwargs_pinned"], where)
    agent = cfg.all_tasks()[names.index(name)].agent
    policy = LocalPolicy(info["obs_dim"], info["act_dim"], agent.actor_hidden)
    params = {k: v.numpy() for k, v in states[name]["actor"].items()}
    policy.load(PolicyWeights(int(info["version"]), params))
    return policy, cfg, name


def _check_builds(env_id: str, kwargs: dict[str, Any], where: str) -> None:
    """Raise :class:`CheckpointError` unless ``kwargs`` still build ``env_id`` (a pin written by another
    version can name a field this one has not)."""
    refused = f"{where} builds no {env_id} in this version"
    try:
        make_vector_env(env_id, 1, **kwargs).close()
    except ValidationError as e:
        raise CheckpointError(format_validation_error(refused, e)) from None
    except (TypeError, ValueError) as e:
        first = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise CheckpointError(f"{refused} ({first})") from None


def _with_env_kwargs(config: dict[str, Any], index: int, kwargs: dict[str, Any]) -> ExperimentConfig:
    """The run config ``config`` with the env kwargs of its task number ``index`` (0: the top-level one)
    replaced by ``kwargs``."""
    config = copy.deepcopy(config)
    holder = config if index == 0 else config["tasks"][index - 1]
    holder.setdefault("env", {})["kwargs"] = kwargs
    return ExperimentConfig.model_validate(config)


def init_learners(directory: Path, learners: dict[str, DDPGLearner]) -> None:
    """Load ``directory``'s learner states into ``learners`` (``--init-from``): by task name, or the
    checkpoint's only task for any name; ``ValueError`` names a task with no state or one that does
    not fit. Update counts restart at 0: the update cap and TD3's delay count this run's updates."""
    states, _ = load_run_checkpoint(directory)
    for name, learner in learners.items():
        state = states.get(name, next(iter(states.values())) if len(states) == 1 else None)
        if state is None:
            raise ValueError(f"--init-from {directory}: no learner for task {name!r} (has {sorted(states)})")
        try:
            learner.load_state_dict(state)
        except (RuntimeError, KeyError, ValueError) as e:
            raise ValueError(f"--init-from {directory}: its networks do not fit task {name!r}: {e}") from None
        learner.updates = 0
