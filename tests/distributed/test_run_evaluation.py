"""A finished evaluation taken into its task: its figures recorded, and ``best/``'s search moved on only by
a result that ranks above the best so far (by ``run.best_by``), with the learners that result scored."""

from __future__ import annotations

import math

from actors.evaluate import EvalResult
from distributed.checkpoints import LearnerSnapshot
from distributed.run_evaluation import take_result
from distributed.task_state import TaskState


def _running(env_steps: int) -> TaskState:
    """A task whose evaluation runs on the learners of ``env_steps`` (no learner or env needed here)."""
    task = TaskState(cfg=None, name="ship", learner=None, spec=None)
    task.eval_ref, task.eval_snapshot = "running", LearnerSnapshot({}, env_steps, 7, 1.5 * env_steps)
    return task


def test_a_better_result_is_the_new_best_with_the_learners_it_scored():
    task = _running(100)
    snap = task.eval_snapshot
    assert take_result(task, EvalResult([1.0, 3.0], [True, False], [True, True]), "success") is snap
    assert task.eval_ref is None and task.eval_snapshot is None
    assert (task.eval_return, task.eval_success, task.eval_survival) == (2.0, 0.5, 1.0)
    assert task.best_key == (0.5, 2.0) and task.best_return == 2.0 and task.best_at == (100, 150.0)


def test_a_result_that_does_not_rank_higher_is_recorded_but_keeps_the_best():
    task = _running(100)
    take_result(task, EvalResult([5.0], [True], [True]), "success")
    task.eval_ref, task.eval_snapshot = "running", LearnerSnapshot({}, 200, 9, 300.0)
    assert (
        take_result(task, EvalResult([9.0], [False], [True]), "success") is None
    )  # higher return, less success
    assert task.eval_return == 9.0 and task.eval_success == 0.0
    assert task.best_key == (1.0, 5.0) and task.best_at == (100, 150.0)
    task.eval_ref, task.eval_snapshot = "running", LearnerSnapshot({}, 300, 9, 400.0)
    assert take_result(task, EvalResult([5.0], [True], [True]), "success") is None  # a tie is no new best


def test_a_nan_return_never_becomes_the_best():
    task = _running(100)
    assert take_result(task, EvalResult([math.nan], None, [False]), "return") is None
    assert task.best_at is None and task.best_key == (-math.inf,) and math.isnan(task.eval_return)
