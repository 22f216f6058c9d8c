"""Evaluation as a Ray task, so the learner loop never waits for it."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import ray
import torch
import yaml

from actors.evaluate import EvalResult, evaluate
from actors.policy import LocalPolicy
from actors.scenario_eval import as_eval_result, run_scenarios
from distributed.checkpoints import load_policy
from distributed.config import TaskConfig
from distributed.env_spec import EnvSpec
from envs.factory import make_vector_env
from envs.frame_stack import base_task
from envs.ship.scenarios import Scenario, load_scenarios
from envs.ship.tasks import ShipTask
from learner.batch import PolicyWeights
from learner.checkpoint import CheckpointError

EVAL_SEED_OFFSET = 12345  # a run's evaluation episodes are seeded run.seed + this: apart from its actors'


def load_eval_scenarios(task: TaskConfig) -> list[Scenario] | None:
    """``task.eval_scenarios`` read and checked against the task's env (``None`` when it is unset)."""
    path = task.eval_scenarios
    if path is None:
        return None
    try:
        scenarios = load_scenarios(path)
    except (OSError, ValueError, yaml.YAMLError) as e:
        raise ValueError(f"eval_scenarios: cannot read {path}: {e}") from e
    if not scenarios:
        raise ValueError(f"eval_scenarios: {path} holds no scenarios")
    env = make_vector_env(task.env.id, len(scenarios), **task.env.kwargs)
    try:
        if not isinstance(base_task(getattr(env, "task", None)), ShipTask):
            raise ValueError(f"eval_scenarios: {task.env.id} is not a ship env (scenarios are ship starts)")
        try:  # a scenario the task cannot fly (e.g. docks for a task without sensors) fails here
            env.reset(seed=0, options={"scenario": scenarios})
        except ValueError as e:
            raise ValueError(f"eval_scenarios: {path} does not fit {task.env.id}: {e}") from e
    finally:
        env.close()
    return scenarios


def evaluate_weights(
    task: TaskConfig,
    weights: PolicyWeights,
    episodes: int,
    seed: int,
    scenarios: list[Scenario] | None = None,
) -> EvalResult:
    """Noise-free episodes of ``weights`` on ``task``'s env: ``episodes`` seeded ones, or one per scenario."""
    torch.set_num_threads(1)
    env = make_vector_env(task.env.id, 1, **task.env.kwargs)
    policy = LocalPolicy(
        env.single_observation_space.shape[0], env.single_action_space.shape[0], task.agent.actor_hidden
    )
    env.close()
    policy.load(weights)
    return evaluate_policy(task, policy, episodes, seed, scenarios)


def evaluate_policy(
    task: TaskConfig, policy: LocalPolicy, episodes: int, seed: int, scenarios: list[Scenario] | None = None
) -> EvalResult:
    """Noise-free episodes of ``policy`` on ``task``'s env: ``episodes`` seeded ones, or one per scenario."""
    if scenarios is not None:
        results, _ = run_scenarios(task.env.id, task.env.kwargs, policy, scenarios)
        return as_eval_result(results)
    return evaluate(task.env.id, policy, episodes=episodes, seed=seed, env_kwargs=task.env.kwargs)


def load_reference(task: TaskConfig, spec: EnvSpec) -> LocalPolicy | None:
    """``task.compare_with``'s policy, checked to fit ``task``'s env (``None`` when it is unset)."""
    if task.compare_with is None:
        return None
    try:
        policy, _, _ = load_policy(Path(task.compare_with))
    except (OSError, CheckpointError, KeyError, ValueError) as e:  # ValueError: its config, its layers
        first = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise ValueError(f"compare_with: cannot load {task.compare_with}: {first}") from None
    if (policy.obs_dim, policy.act_dim) != (spec.obs_dim, spec.act_dim):
        raise ValueError(
            f"compare_with: {task.compare_with} maps {policy.obs_dim} observations to {policy.act_dim} "
            f"actions, {task.env.id} has {spec.obs_dim} and {spec.act_dim}"
        )
    return policy


def selection_key(result: EvalResult, best_by: str) -> tuple[float, ...]:
    """What ``RUN_DIR/best`` maximises for ``run.best_by``: the mean return, or the success or survival
    rate with ties broken by the mean return (compare keys with ``>``)."""
    if best_by == "return":
        return (result.mean_return,)
    rate = result.success_rate if best_by == "success" else result.survival_rate
    return (-math.inf if rate is None else rate, result.mean_return)


# Any: Ray's RemoteFunction overloads fit neither a default argument nor an ObjectRef passed for weights
evaluate_remote: Any = ray.remote(num_cpus=0, max_retries=0)(evaluate_weights)
