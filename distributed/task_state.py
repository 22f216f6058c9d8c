"""The per-task state of a training run: its learner, actors, evaluation and ``best/`` search."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from actors.policy import LocalPolicy
from distributed.checkpoints import LearnerSnapshot
from distributed.config import TaskConfig
from distributed.env_spec import EnvSpec
from envs.ship.scenarios import Scenario
from learner.batch import TransitionBatch
from learner.ddpg import DDPGLearner


@dataclass
class TaskState:
    """One task of a run (:class:`distributed.run.Trainer` holds one per task)."""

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
