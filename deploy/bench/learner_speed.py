"""``tether bench learner``: learner updates/s at batch 64-1024 against a plain eager loop and the
compute ceiling, (figure 2 of ``tether bench core``) with the replay remote vs in-process, and one
learner against the PQL split (``learner.split``).

Every figure is the best of ``rounds`` interleaved timings; our learner runs the Pendulum config's agent
(256-256, DDPG) at the config's ``learner.torch_threads``.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import torch

from deploy.bench.common import TASK, local_ray, machine, pendulum_config, synthetic_batch
from deploy.bench.compute_ceiling import compute_ceiling, ddpg_update_matmuls
from deploy.bench.learner_split import SplitSizes, split_figures
from deploy.bench.learner_updates import PENDULUM_DIMS, REPLAY_OVERRIDES, LearnerSizes, learner_updates
from deploy.bench.plain_ddpg import PlainDDPG
from deploy.bench.report import format_learner_table
from distributed.shard import ReplayShard
from learner.batch import SampleBatch
from learner.ddpg import DDPGLearner

BATCHES = (64, 128, 256, 1024)
CEILING_GOAL = 0.8
GOAL_BATCHES = (128, 256)
DISTINCT_BATCHES = 4  # cycled through, so no figure times one batch staying in cache


@dataclass(frozen=True)
class SpeedSizes:
    """How much work one run does."""

    updates_at_128: int  # timed updates per figure at batch 128, scaled by 128 / batch (at least 10)
    warmup_updates: int  # untimed first updates (the compiled learner compiles here)
    rounds: int
    matmul_reps: int
    remote: LearnerSizes
    split: SplitSizes
    batches: tuple[int, ...] = BATCHES  # each compiles its own graphs (tens of seconds on a cold cache)


FULL = SpeedSizes(
    200, 5, rounds=3, matmul_reps=50, remote=LearnerSizes(500, rounds=3), split=SplitSizes(500, rounds=3)
)
QUICK = SpeedSizes(
    10,
    warmup_updates=1,
    rounds=1,
    matmul_reps=2,
    remote=LearnerSizes(10, 1, 1_000, 2),
    split=SplitSizes(16, 1, 1_000, 16, cases=(("ddpg", 16),)),
    batches=(128,),
)


def _updates_per_s(update: Callable[[SampleBatch], object], batches: list[SampleBatch], n: int) -> float:
    t0 = time.perf_counter()
    for i in range(n):
        update(batches[i % len(batches)])
    return n / (time.perf_counter() - t0)


def _sampled(shard: ReplayShard, batch: int) -> SampleBatch:
    """A batch of ``batch`` rows; ``RuntimeError`` if the shard holds sampling back (it never should here:
    ``REPLAY_OVERRIDES`` has no rate limit and a ``min_size`` of 1)."""
    sampled = shard.sample(TASK, batch)
    if sampled is None:
        raise RuntimeError(f"the benchmark shard refused a batch of {batch} (check REPLAY_OVERRIDES)")
    return sampled


def _batch_figures(batch: int, s: SpeedSizes) -> dict[str, Any]:
    obs_dim, act_dim = PENDULUM_DIMS
    shard = ReplayShard({TASK: PENDULUM_DIMS}, pendulum_config(*REPLAY_OVERRIDES).replay)
    shard.insert(TASK, synthetic_batch(4 * batch, obs_dim, act_dim))
    batches = [_sampled(shard, batch) for _ in range(DISTINCT_BATCHES)]
    agent = pendulum_config(f"agent.batch_size={batch}").agent
    updaters: dict[str, Callable[[SampleBatch], object]] = {
        "plain": PlainDDPG(obs_dim, act_dim, agent.actor_hidden, agent.gamma, agent.tau).update,
        "eager": DDPGLearner(obs_dim, act_dim, agent).update,
        "compiled": DDPGLearner(obs_dim, act_dim, agent.model_copy(update={"compile": True})).update,
    }
    n = max(10, s.updates_at_128 * 128 // batch)
    best = dict.fromkeys(updaters, 0.0)
    for update in updaters.values():
        _updates_per_s(update, batches, s.warmup_updates)
    for _ in range(s.rounds):
        for name, update in updaters.items():
            best[name] = max(best[name], _updates_per_s(update, batches, n))
    ceiling = compute_ceiling(ddpg_update_matmuls(obs_dim, act_dim, agent.actor_hidden, batch), s.matmul_reps)
    ours = max(best["eager"], best["compiled"])
    goal = CEILING_GOAL if batch in GOAL_BATCHES else None
    return {
        "batch": batch,
        **{f"{name}_per_s": rate for name, rate in best.items()},
        "ceiling_per_s": ceiling.updates_per_s,
        "gflops_per_s": ceiling.gflops_per_s,
        "mflops_per_update": ceiling.flops_per_update / 1e6,
        "eager_ratio": best["eager"] / ceiling.updates_per_s,
        "compiled_ratio": best["compiled"] / ceiling.updates_per_s,
        "goal": goal,
        "goal_met": None if goal is None else ours / ceiling.updates_per_s >= goal,
    }


def run_learner_bench(*, as_json: bool = False, quick: bool = False) -> dict[str, Any]:
    """Run every figure, print the table (or one JSON object), and return the result."""
    s = QUICK if quick else FULL
    threads = pendulum_config().learner.threads(0)
    torch.set_num_threads(threads)
    result: dict[str, Any] = {"machine": {**machine(quick), "torch_threads": threads}}
    result["batches"] = [_batch_figures(b, s) for b in s.batches]
    with local_ray():
        result["remote"] = [learner_updates(s.remote, f"agent.compile={c}") for c in (False, True)]
        result["split"] = split_figures(s.split)
    print(json.dumps(result) if as_json else format_learner_table(result), flush=True)
    return result
