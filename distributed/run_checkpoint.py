"""A run's ``checkpoint/`` and ``best/``: what they record of every task, and reading one back for
``--resume``; and whether a run folder already holds a run."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from distributed.checkpoints import LearnerSnapshot, load_run_checkpoint, save_run_checkpoint
from distributed.config import ExperimentConfig
from distributed.task_state import TaskState


def held_run(run_dir: Path) -> str | None:
    """What of an earlier run ``run_dir`` holds (a checkpoint, replay segments), or None."""
    if (run_dir / "checkpoint").exists() or (run_dir / ".checkpoint.old").exists():
        return "a checkpoint"
    if any((run_dir / "replay").glob("shard-*/segment-*")):
        return "replay segments"
    return None


def check_run_dir(run_dir: Path, resume: bool, init_from: Path | None) -> None:
    """``ValueError`` unless ``run_dir`` fits the start asked for: a new run (``init_from`` or not) needs a
    folder without a run, ``--resume`` continues the one there."""
    if resume and init_from is not None:
        raise ValueError("--resume and --init-from exclude each other: resume continues a run")
    if not resume and held_run(run_dir):
        raise ValueError(
            f"{run_dir} already holds a run ({held_run(run_dir)}): continue it with --resume, "
            "or give a new --run-dir (a new run never restores an old run's replay)"
        )


@dataclass(frozen=True)
class RunCounters:
    """The run's counters as its checkpoint saved them."""

    updates: int
    elapsed_s: float
    env_steps: int  # a resumed replay may count fewer (a wrapped ring, a lost ``pruned.json``)


def write_run_checkpoint(
    directory: Path, cfg: ExperimentConfig, tasks: dict[str, TaskState], snap: LearnerSnapshot
) -> None:
    """Write ``snap`` to ``directory`` with every task's env, evaluation and ``best/`` search."""
    meta = {
        "config": cfg.model_dump(mode="json"),
        "updates": snap.updates,
        "env_steps": snap.env_steps,
        "elapsed_s": snap.elapsed_s,
        "tasks": {n: _task_meta(cfg, t, snap.states[n]["version"]) for n, t in tasks.items()},
    }
    save_run_checkpoint(directory, snap.states, meta)


def _task_meta(cfg: ExperimentConfig, t: TaskState, version: int) -> dict[str, Any]:
    return {
        "env_id": t.cfg.env.id,
        "env_kwargs_pinned": t.spec.pinned_kwargs,
        "obs_dim": t.spec.obs_dim,
        "act_dim": t.spec.act_dim,
        "reward_weights": t.spec.reward_weights,
        "version": version,
        "best_return": t.best_return if math.isfinite(t.best_return) else None,
        "best_key": list(t.best_key) if math.isfinite(t.best_key[0]) else None,
        "best_by": cfg.run.best_by,
        "best_at": None if t.best_at is None else list(t.best_at),
        "eval_scenarios": t.cfg.eval_scenarios,
        "eval_return": t.eval_return,
        "eval_success": t.eval_success,
        "eval_survival": t.eval_survival,
    }


def restore_run(directory: Path, cfg: ExperimentConfig, tasks: dict[str, TaskState]) -> RunCounters:
    """Load ``directory``'s learners into ``tasks`` and their ``best/`` search where it ranked by the same
    ``run.best_by`` on the same evaluation (else it restarts); the checkpoint's counters."""
    states, meta = load_run_checkpoint(directory)
    for name, task in tasks.items():
        if name not in states:
            raise ValueError(f"--resume: checkpoint has no learner for task {name!r}")
        task.learner.load_state_dict(states[name])
        saved = meta["tasks"][name]
        basis = (saved.get("best_by", "return"), saved.get("eval_scenarios"))
        if basis == (cfg.run.best_by, task.cfg.eval_scenarios):
            task.best_return = saved.get("best_return") or -math.inf
            task.best_key = tuple(saved.get("best_key") or (task.best_return,))
            if saved.get("best_at") is not None:
                task.best_at = (int(saved["best_at"][0]), float(saved["best_at"][1]))
    return RunCounters(
        int(meta.get("updates", 0)), float(meta.get("elapsed_s", 0.0)), int(meta.get("env_steps", 0))
    )
