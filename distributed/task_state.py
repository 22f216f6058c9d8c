"""The per-task state of a training run: its learner, actors, evaluation and ``best/`` search."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from actors.policy import LocalPolicy
from distributed.checkpoints import LearnerSnapshot
from distributed.config import ExperimentConfig, TaskConfig
from distributed.demos import read_demos
from distributed.env_spec import EnvSpec, env_spec
from distributed.evaluation import load_eval_scenarios, load_reference
from envs.ship.scenarios import Scenario
from learner.batch import TransitionBatch
from learner.ddpg import DDPGLearner
from learner.ports import PolicySteps


@dataclass
class TaskState:
    """One task of a run (:class:`distributed.run_loop.RunLoop` holds one per task)."""

    cfg: TaskConfig
    name: str
    learner: DDPGLearner
    spec: EnvSpec
    actors: list[Any] = field(default_factory=list)
    runs: dict[int, Any] = field(default_factory=dict)
    eval_ref: Any = None
    eval_snapshot: LearnerSnapshot | None = None  # the learners as the running evaluation got them
    eval_return: float | None = None
    eval_success: float | None = None
    eval_survival: float | None = None
    best_return: float = -math.inf
    best_key: tuple[float, ...] = (-math.inf,)
    best_at: tuple[int, float] | None = None  # (env steps, run seconds) of the weights best/ holds
    restarts: int = 0
    unavailable_since: dict[int, float] = field(default_factory=dict)  # actor -> its last counted restart
    demos: list[tuple[str, TransitionBatch]] = field(default_factory=list)
    scenarios: list[Scenario] | None = None  # what evaluation flies instead of seeded episodes
    reference: LocalPolicy | None = None  # cfg.compare_with's policy, flown when the run ends
    cap_base: tuple[int, int] = (0, 0)  # (updates, env steps) when this process started: the cap's origin
    policy_steps: PolicySteps | None = None  # learner.split: where the actor's steps run


def build_tasks(cfg: ExperimentConfig) -> dict[str, TaskState]:
    """A fresh :class:`TaskState` per task of ``cfg``, by task name: its learner (seeded ``run.seed`` +
    its index), demos, evaluation scenarios and reference, each checked against the task's env."""
    tasks = {}
    for i, tc in enumerate(cfg.all_tasks()):
        spec = env_spec(tc)
        if cfg.run.best_by == "success" and not spec.reports_success:
            raise ValueError(f"run.best_by: success, but {tc.env.id} reports no info['success']")
        learner = DDPGLearner(spec.obs_dim, spec.act_dim, tc.agent, cfg.run.seed + i, spec.reward_weights)
        demos, scenarios = read_demos(tc.demos, spec), load_eval_scenarios(tc)
        tasks[tc.task_name] = TaskState(
            tc, tc.task_name, learner, spec, demos=demos, scenarios=scenarios,
            reference=load_reference(tc, spec),
        )  # fmt: skip
    return tasks
