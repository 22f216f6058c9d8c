"""What a run shows while it trains: a progress bar, a one-line status, and ``metrics.jsonl``."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from tqdm import tqdm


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
    """The progress bar (over env steps, or seconds without a step limit) and the JSONL metrics file."""

    def __init__(self, run_dir: Path, total_steps: int | None, enabled: bool) -> None:
        self.metrics = open(Path(run_dir) / "metrics.jsonl", "a", buffering=1)
        self.bar = tqdm(total=total_steps, unit="step", dynamic_ncols=True, disable=not enabled)
        self.t0 = time.monotonic()

    def update(self, env_steps: int, snapshot: dict[str, Any]) -> None:
        """Advance the bar to ``env_steps``, show the status line, append ``snapshot`` to the metrics."""
        self.bar.n = env_steps
        self.bar.set_postfix_str(status_line(snapshot), refresh=True)
        self.metrics.write(json.dumps({"t": time.monotonic() - self.t0, **snapshot}) + "\n")

    def close(self) -> None:
        """Finish the bar and close the metrics file."""
        self.bar.close()
        self.metrics.close()
