"""A run's evaluations: each finished one taken into its task (and ``best/``'s search), and each task's
``compare_with`` policy flown on the same evaluation once the run has stopped."""

from __future__ import annotations

import logging

from actors.evaluate import EvalResult
from distributed.checkpoints import LearnerSnapshot
from distributed.config import RunConfig
from distributed.evaluation import EVAL_SEED_OFFSET, evaluate_policy, selection_key
from distributed.run_summary import ReferenceEval
from distributed.task_state import TaskState

log = logging.getLogger("distributed.run")  # a run's log lines keep one name, whichever module logs


def take_result(task: TaskState, result: EvalResult, best_by: str) -> LearnerSnapshot | None:
    """Record the running evaluation's ``result`` in ``task``; the learners it scored if they are the new
    best (what ``best/`` then holds), else None."""
    task.eval_ref, evaluated, task.eval_snapshot = None, task.eval_snapshot, None
    task.eval_return = result.mean_return
    task.eval_success, task.eval_survival = result.success_rate, result.survival_rate
    key = selection_key(result, best_by)
    if evaluated is None or not key > task.best_key:
        return None
    task.best_key, task.best_return = key, result.mean_return
    task.best_at = (evaluated.env_steps, evaluated.elapsed_s)
    return evaluated


def fly_references(run: RunConfig, tasks: dict[str, TaskState]) -> tuple[ReferenceEval, ...]:
    """Each task's ``compare_with`` policy on the task's own evaluation episodes or scenarios."""
    out = []
    for name, task in tasks.items():
        if task.reference is None or task.cfg.compare_with is None:
            continue
        log.info("flying %s on %s's evaluation", task.cfg.compare_with, name)
        result = evaluate_policy(
            task.cfg, task.reference, run.eval_episodes, run.seed + EVAL_SEED_OFFSET, task.scenarios
        )
        value = selection_key(result, run.best_by)[0]
        out.append(ReferenceEval(name, task.cfg.compare_with, run.best_by, value, result.mean_return))
    return tuple(out)
