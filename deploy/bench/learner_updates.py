"""Figure 2: learner updates/s sampling a Ray replay shard (as ``distributed/run.py`` does) vs in-process."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import ray
import torch

from deploy.bench.common import TASK, pendulum_config, ratio_row, synthetic_batch
from distributed.replay_client import ReplayClient
from distributed.shard import ReplayShard
from learner.batch import SampleBatch
from learner.ddpg import DDPGLearner

LEARNER_GOAL = 0.95  # the learner never waits: remote replay costs it at most 5 %
PENDULUM_DIMS = (3, 1)
# a replay that samples on demand: no rate limit, no minimum fill, nothing written to disk
REPLAY_OVERRIDES = ("replay.samples_per_insert=null", "replay.persist=false", "replay.min_size=1")


@dataclass(frozen=True)
class LearnerSizes:
    """How much work the learner figure does."""

    updates: int
    rounds: int = 1  # alternate in-process / remote this many times and keep the best of each
    rows: int = 10_000
    warmup_updates: int = 10


def _updates_per_s(
    next_batch: Callable[[], SampleBatch | None], learner: DDPGLearner, s: LearnerSizes
) -> float:
    def run(n: int) -> float:
        t0 = time.perf_counter()
        done = 0
        while done < n:
            batch = next_batch()
            if batch is not None:
                learner.update(batch)
                done += 1
        return n / (time.perf_counter() - t0)

    run(s.warmup_updates)
    return run(s.updates)


def learner_updates(s: LearnerSizes, *overrides: str) -> dict[str, Any]:
    """Updates/s of the Pendulum config's learner (with ``--set``-style ``overrides``): replay remote
    (1 shard, sampled as a run does) vs local."""
    cfg = pendulum_config(*REPLAY_OVERRIDES, *overrides)
    agent, rc = cfg.agent, cfg.replay
    threads = cfg.learner.threads(0)  # no sim actors here
    torch.set_num_threads(threads)
    data = synthetic_batch(s.rows, *PENDULUM_DIMS)
    specs: dict[str, tuple[int, ...]] = {TASK: PENDULUM_DIMS}
    local = ReplayShard(specs, rc)
    local.insert(TASK, data)
    # a Ray actor handle: Ray's stubs type its methods as plain callables (no .remote)
    remote: Any = ray.remote(ReplayShard).options(num_cpus=0).remote(specs, rc)
    ray.get(remote.insert.remote(TASK, data))
    client = ReplayClient([remote], rc, cfg.run.call_timeout_s, prefetch=cfg.learner.prefetch_batches)
    client.refresh()
    learner = DDPGLearner(*PENDULUM_DIMS, agent)
    best_local = best_remote = 0.0
    try:
        for _ in range(s.rounds):
            best_local = max(
                best_local, _updates_per_s(lambda: local.sample(TASK, agent.batch_size), learner, s)
            )
            best_remote = max(
                best_remote, _updates_per_s(lambda: client.next_batch(TASK, agent.batch_size), learner, s)
            )
    finally:
        ray.kill(remote)
    return {
        "batch": agent.batch_size,
        "hidden": list(agent.actor_hidden),
        "compile": agent.compile,
        "torch_threads": threads,
        "updates_ray_per_s": best_remote,
        "updates_local_per_s": best_local,
        **ratio_row(best_remote, best_local, LEARNER_GOAL),
    }
