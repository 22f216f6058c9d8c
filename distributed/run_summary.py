"""A run's last word: where its checkpoints are, its best evaluation per task, why it stopped, and how to
look at it; printed as a run's closing lines and written to ``RUN_DIR/summary.json``."""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # annotations only: the CLI reads summaries without importing the run (Ray, torch)
    from distributed.config import ExperimentConfig
    from distributed.task_state import TaskState

SUMMARY_FILE = "summary.json"


@dataclass(frozen=True)
class BestEval:
    """A task's best evaluation: ``value`` is what ``run.best_by`` ranks (the mean return, or the success
    or survival rate), scored by the weights of ``env_steps`` / ``elapsed_s`` (wall time of the run)."""

    task: str
    best_by: str
    value: float
    mean_return: float
    env_steps: int
    elapsed_s: float


@dataclass(frozen=True)
class ReferenceEval:
    """A shipped policy (``policy``, the task's ``compare_with``) flown on the task's own evaluation as the
    run ended: ``value`` as in :class:`BestEval`."""

    task: str
    policy: str
    best_by: str
    value: float
    mean_return: float


@dataclass(frozen=True)
class RunEnd:
    """How a run ended: why, and its counts (``inserted``: the rows each task's replay took in)."""

    stop_reason: str
    env_steps: int
    updates: int
    elapsed_s: float
    inserted: dict[str, int]


@dataclass(frozen=True)
class RunSummary:
    """What ``tether train`` prints last and writes to ``RUN_DIR/summary.json``."""

    run_dir: str
    stop_reason: str
    env_steps: int
    updates: int
    elapsed_s: float
    checkpoint: str | None  # None: no checkpoint was written (the run diverged before its first)
    best_dir: str | None  # None: no evaluation finished
    best: tuple[BestEval, ...]
    references: tuple[ReferenceEval, ...]
    no_update: str | None  # why the learner never updated, when it did not
    eval_command: str | None
    view_commands: tuple[str, ...]  # empty without a saved recording


def summarize(
    cfg: ExperimentConfig,
    run_dir: Path,
    tasks: dict[str, TaskState],
    ended: RunEnd,
    references: tuple[ReferenceEval, ...],
) -> RunSummary:
    """The summary of the run in ``run_dir`` that ``ended`` so, from its tasks and the folders on disk."""
    best = tuple(
        BestEval(n, cfg.run.best_by, t.best_key[0], t.best_return, *t.best_at)
        for n, t in tasks.items()
        if t.best_at is not None
    )
    checkpoint, best_dir = run_dir / "checkpoint", run_dir / "best"
    has = {d: (d / "meta.json").is_file() for d in (checkpoint, best_dir)}
    evaluated = best_dir if has[best_dir] else checkpoint if has[checkpoint] else None
    saved = cfg.rerun.mode == "save"
    return RunSummary(
        run_dir=str(run_dir),
        stop_reason=ended.stop_reason,
        env_steps=ended.env_steps,
        updates=ended.updates,
        elapsed_s=ended.elapsed_s,
        checkpoint=str(checkpoint) if has[checkpoint] else None,
        best_dir=str(best_dir) if has[best_dir] else None,
        best=best,
        references=references,
        no_update=None if ended.updates else why_no_update(ended, cfg.replay.min_size),
        eval_command=None if evaluated is None else f"tether eval --checkpoint {evaluated}",
        view_commands=(f"tether view {run_dir}", f"tether view {run_dir} --web") if saved else (),
    )


def why_no_update(ended: RunEnd, min_size: int) -> str:
    """The likely reason the learner never updated, from what the run counted."""
    if ended.env_steps == 0:
        return (
            "no env step reached the replay: the run ended while its actors were starting "
            "(give it more --max-seconds)"
        )
    if any(n < min_size for n in ended.inserted.values()):
        return (
            f"the replay held {ended.env_steps} env steps, fewer than replay.min_size={min_size}: "
            "train longer, or lower replay.min_size"
        )
    return "the replay held enough rows, but no batch was sampled before the run stopped"


def write_summary(summary: RunSummary) -> Path:
    """Write ``summary`` to ``RUN_DIR/summary.json`` atomically (a temp file, then a rename)."""
    path = Path(summary.run_dir) / SUMMARY_FILE
    tmp = path.with_name(f".{SUMMARY_FILE}.tmp-{os.getpid()}")
    tmp.write_text(json.dumps(asdict(summary), indent=1) + "\n")
    os.replace(tmp, path)
    return path


def _clock(seconds: float) -> str:
    m, s = divmod(round(seconds), 60)
    return f"{m // 60}:{m % 60:02d}:{s:02d}"


def _figure(best: BestEval | ReferenceEval) -> str:
    if best.best_by == "return":
        return f"mean return {best.mean_return:.2f}"
    return f"{best.best_by} {best.value:.1%} (mean return {best.mean_return:.2f})"


def summary_lines(summary: RunSummary) -> list[str]:
    """The run's closing lines, for a person."""
    elapsed = _clock(summary.elapsed_s)
    lines = [
        f"run finished: {summary.env_steps} env steps, {summary.updates} updates in {elapsed}",
        f"stopped: {summary.stop_reason}",
    ]
    if summary.no_update is not None:
        lines.append(f"the learner never updated: {summary.no_update}")
    lines.append(f"checkpoint: {summary.checkpoint or 'none written'}")
    lines.append(f"best: {summary.best_dir or 'none (no evaluation finished)'}")
    for b in summary.best:
        at = f"at {b.env_steps} env steps, {_clock(b.elapsed_s)}"
        lines.append(f"  {b.task}: best evaluation {_figure(b)} {at}")
    for r in summary.references:
        lines.append(f"  {r.task}: {r.policy} on the same evaluation: {_figure(r)}")
    if summary.eval_command is not None:
        lines.append(f"evaluate: {summary.eval_command}")
    lines += [f"view: {c}" for c in summary.view_commands]
    run_dir = Path(summary.run_dir)
    lines.append(f"metrics: {run_dir / 'metrics.jsonl'}   summary: {run_dir / SUMMARY_FILE}")
    return lines
