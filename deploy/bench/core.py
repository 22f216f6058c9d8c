"""``tether bench core``: the distributed core's figures next to their in-process (or SB3) baselines.

Replay insert/sample throughput, learner updates/s, env steps/s, replay memory and wall-clock to a
Pendulum return, printed as one table (or one JSON object) from one run. ``quick`` shrinks every size to a
smoke test and skips the learning-time race.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

from deploy.bench.acting import SHIP, ActingSizes, acting
from deploy.bench.common import local_ray, machine
from deploy.bench.learner_updates import LearnerSizes, learner_updates
from deploy.bench.learning import time_to_return
from deploy.bench.memory import replay_memory_fresh
from deploy.bench.replay_throughput import ReplaySizes, replay_throughput
from deploy.bench.report import format_table


@dataclass(frozen=True)
class BenchSizes:
    """Every size of one run."""

    replay: ReplaySizes
    learner: LearnerSizes
    acting: ActingSizes
    memory_rows: int
    learning_cap_s: float | None  # None: skip the learning-time race


FULL = BenchSizes(
    ReplaySizes(insert_calls=3000, sample_calls=3000),
    LearnerSizes(updates=500, rounds=3),
    ActingSizes(seconds=10.0, envs=(("Pendulum-v1", 2), (SHIP, 64))),
    memory_rows=1_000_000,
    learning_cap_s=300.0,
)
QUICK = BenchSizes(
    ReplaySizes(insert_calls=100, sample_calls=100, capacity=10_000),
    LearnerSizes(updates=10, rows=1_000, warmup_updates=2),
    ActingSizes(seconds=1.0),
    memory_rows=10_000,
    learning_cap_s=None,
)


def run_core_bench(*, as_json: bool = False, quick: bool = False) -> dict[str, Any]:
    """Run every figure, print the table (or one JSON object), and return the result."""
    sizes = QUICK if quick else FULL
    result: dict[str, Any] = {"machine": machine(quick), "memory": replay_memory_fresh(sizes.memory_rows)}
    with local_ray():
        result["replay"] = replay_throughput(sizes.replay)
        result["learner"] = learner_updates(sizes.learner)
        result["acting"] = acting(sizes.acting)
    if sizes.learning_cap_s is None:
        result["pendulum"] = {"skipped": "quick mode"}
    else:
        result["pendulum"] = time_to_return(sizes.learning_cap_s)
    print(json.dumps(result) if as_json else format_table(result), flush=True)
    return result
