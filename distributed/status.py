"""What a run shows while it trains: a progress bar, a one-line status, and ``metrics.jsonl``."""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tqdm import tqdm

from distributed.task_state import TaskState


def merge_replay_stats(per_shard: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Sum sizes/inserts/samples per task and source over shards; newest version per actor."""
    merged: dict[str, dict[str, Any]] = {}
    for shard in per_shard:
        for task, st in shard.items():
            m = merged.setdefault(task, {"size": {}, "inserted": {}, "sampled": {}, "actor_versions": {}})
            for key in ("size", "inserted", "sampled"):
                for src, n in st[key].items():
                    m[key][src] = m[key].get(src, 0) + n
            for actor, v in st["actor_versions"].items():
                m["actor_versions"][actor] = max(v, m["actor_versions"].get(actor, 0))
    return merged


@dataclass(frozen=True)
class RunCounts:
    """The run's counts at a status: env steps and updates, their rates since the last status, and the
    failed calls per remote part."""

    env_steps: int
    updates: int
    env_steps_per_s: float
    updates_per_s: float
    remote_failures: dict[str, int]


def run_snapshot(
    counts: RunCounts,
    tasks: dict[str, TaskState],
    replay: dict[str, dict[str, Any]],
    losses: dict[str, dict[str, float]],
    rig: dict[str, Any] | None,
) -> dict[str, Any]:
    """What a status shows and ``metrics.jsonl`` keeps: ``counts``, and per task its replay (merged
    ``replay`` stats; empty if the replay did not answer), learner, evaluation and last ``losses``."""
    per_task = {}
    for n, t in tasks.items():
        st = replay.get(n, {"size": {}, "actor_versions": {}, "sampled": {}})
        per_task[n] = {
            "replay_size": st["size"],
            "sampled": st["sampled"],
            "version": t.learner.version,
            "updates": t.learner.updates,
            "policy_lag": {a: t.learner.version - v for a, v in st["actor_versions"].items()},
            "eval_return": t.eval_return,
            "eval_success": t.eval_success,
            "eval_survival": t.eval_survival,
            "best_return": t.best_return if math.isfinite(t.best_return) else None,
            "actor_restarts": t.restarts,
            **losses.get(n, {}),
        }
    return {
        "env_steps": counts.env_steps,
        "updates": counts.updates,
        "env_steps_per_s": counts.env_steps_per_s,
        "updates_per_s": counts.updates_per_s,
        "tasks": per_task,
        "remote_failures": dict(counts.remote_failures),
        **({"rig": rig} if rig is not None else {}),
    }


class StatusClock:
    """When the next status is due (every ``every_s``), and the env-step and update rates since the last."""

    def __init__(self, every_s: float, t0: float, updates: int) -> None:
        self.every_s, self.at, self.env_steps, self.updates = every_s, t0, 0, updates

    def rates(self, now: float, env_steps: int, updates: int) -> tuple[float, float] | None:
        """``(env steps/s, updates/s)`` since the last status if one is due now (it then counts as given)."""
        dt = now - self.at
        if dt < self.every_s:
            return None
        rates = ((env_steps - self.env_steps) / dt, (updates - self.updates) / dt)
        self.at, self.env_steps, self.updates = now, env_steps, updates
        return rates


def status_line(snapshot: dict[str, Any]) -> str:
    """One line: env steps/s, updates/s, replay size per source, weight version and lag, eval return
    (and success rate where the env reports one)."""
    parts = [f"{snapshot['env_steps_per_s']:.0f} steps/s", f"{snapshot['updates_per_s']:.0f} upd/s"]
    for task, t in snapshot["tasks"].items():
        sizes = "/".join(f"{s}:{n}" for s, n in t["replay_size"].items() if n)
        lag = max(t["policy_lag"].values(), default=0)
        ev = "-" if t["eval_return"] is None else f"{t['eval_return']:.1f}"
        if t.get("eval_success") is not None:
            ev += f" ({t['eval_success']:.0%} success)"
        parts.append(f"{task}[replay {sizes or 0} v{t['version']} lag<={lag} eval {ev}]")
    if rig := snapshot.get("rig"):
        parts.append(rig_part(rig))
    return " | ".join(parts)


def rig_part(rig: dict[str, Any]) -> str:
    """The rig's part of the status line: episodes, trips, spool delivery and damage, and why it is not
    flying (dead, e-stop, holding for the learner, error)."""
    trips = sum((rig.get("safety_trips") or {}).values())
    text = f"rig ep {rig.get('episodes', 0)} trips {trips} spool {rig.get('pending', 0)} pending"
    if rig.get("spool_corrupt"):
        text += f" {rig['spool_corrupt']} damaged"
    for key, label in (("dead", "dead"), ("estop", "e-stop"), ("error", "error")):
        if rig.get(key):
            text += f" {label}"
    if rig.get("holding_for_learner"):
        text += " holding for the learner"
    return text


class Progress:
    """The progress bar (over env steps, or over seconds when only ``max_seconds`` limits the run) and the
    JSONL metrics file."""

    def __init__(
        self,
        run_dir: Path,
        total_steps: int | None,
        enabled: bool,
        total_seconds: float | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.metrics = open(Path(run_dir) / "metrics.jsonl", "a", buffering=1)
        self.by_time = total_steps is None and total_seconds is not None
        total = round(total_seconds) if self.by_time and total_seconds is not None else total_steps
        unit = "s" if self.by_time else "step"
        # over seconds, tqdm's own rate would read "1.00s/s": the status line carries the rates
        form = (
            "{l_bar}{bar}| {n_fmt}/{total_fmt} s [{elapsed}<{remaining}{postfix}]" if self.by_time else None
        )
        self.bar = tqdm(total=total, unit=unit, dynamic_ncols=True, disable=not enabled, bar_format=form)
        self.clock = clock
        self.t0 = clock()

    def update(self, env_steps: int, snapshot: dict[str, Any]) -> None:
        """Advance the bar (to ``env_steps``, or to the seconds run), show the status line, append
        ``snapshot`` to the metrics."""
        elapsed = self.clock() - self.t0
        self.bar.n = min(round(elapsed), self.bar.total or 0) if self.by_time else env_steps
        self.bar.set_postfix_str(status_line(snapshot), refresh=True)
        self.metrics.write(json.dumps({"t": elapsed, **snapshot}) + "\n")

    def close(self) -> None:
        """Finish the bar and close the metrics file."""
        self.bar.close()
        self.metrics.close()
