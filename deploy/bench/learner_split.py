"""``tether bench learner``'s PQL figure: updates/s of one learner against the split learner (the actor's
steps in a Ray actor of their own, ``learner.split``), both sampling one Ray replay shard as a run does,
alternating in the same run."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import ray
import torch

from deploy.bench.common import TASK, pendulum_config, synthetic_batch
from deploy.bench.learner_updates import PENDULUM_DIMS, REPLAY_OVERRIDES
from distributed.replay_client import ReplayClient
from distributed.shard import ReplayShard
from distributed.split_learner import SplitPolicySteps
from learner.ddpg import DDPGLearner

# (algorithm, learner.exchange_every): the config's default first
SPLIT_CASES = (("ddpg", 16), ("ddpg", 4), ("ddpg", 64), ("td3", 16))


@dataclass(frozen=True)
class SplitSizes:
    """How much work the split figure does."""

    updates: int
    rounds: int
    rows: int = 10_000
    warmup_updates: int = 20
    cases: tuple[tuple[str, int], ...] = SPLIT_CASES


def _updates_per_s(
    client: ReplayClient, learner: DDPGLearner, steps: SplitPolicySteps | None, n: int, batch: int
) -> float:
    """``n`` updates sampled through ``client``; with ``steps``, the actor's steps go there (and the time
    includes the sync that waits for the last of them)."""
    t0 = time.perf_counter()
    done = 0
    while done < n:
        sampled = client.next_batch(TASK, batch)
        if sampled is None:
            continue
        result = learner.update(sampled, actor=steps is None)
        if steps is not None and result.actor_due:
            steps.step(sampled.obs)
        done += 1
    if steps is not None:
        steps.sync()
    return n / (time.perf_counter() - t0)


def split_figure(s: SplitSizes, algo: str, exchange_every: int) -> dict[str, Any]:
    """Updates/s of the Pendulum config's learner (``agent.algo``), one process vs split."""
    cfg = pendulum_config(*REPLAY_OVERRIDES, f"agent.algo={algo}", f"learner.exchange_every={exchange_every}")
    agent, rc = cfg.agent, cfg.replay
    threads = cfg.learner.threads(0)
    torch.set_num_threads(threads)
    remote: Any = ray.remote(ReplayShard).options(num_cpus=0).remote({TASK: PENDULUM_DIMS}, rc)
    ray.get(remote.insert.remote(TASK, synthetic_batch(s.rows, *PENDULUM_DIMS)))
    client = ReplayClient([remote], rc, cfg.run.call_timeout_s, prefetch=cfg.learner.prefetch_batches)
    client.refresh()
    single, split = DDPGLearner(*PENDULUM_DIMS, agent), DDPGLearner(*PENDULUM_DIMS, agent)
    steps = SplitPolicySteps(split, exchange_every, threads, cfg.run.call_timeout_s)
    best = {"single": 0.0, "split": 0.0}
    try:
        _updates_per_s(client, single, None, s.warmup_updates, agent.batch_size)
        _updates_per_s(client, split, steps, s.warmup_updates, agent.batch_size)
        for _ in range(s.rounds):
            for name, learner, half in (("single", single, None), ("split", split, steps)):
                rate = _updates_per_s(client, learner, half, s.updates, agent.batch_size)
                best[name] = max(best[name], rate)
    finally:
        steps.close()
        ray.kill(remote)
    return {
        "algo": algo,
        "exchange_every": exchange_every,
        "batch": agent.batch_size,
        "hidden": list(agent.actor_hidden),
        "torch_threads": threads,
        "single_per_s": best["single"],
        "split_per_s": best["split"],
        "ratio": best["split"] / best["single"],
        "actor_steps_taken": steps.taken,
        "restarts": steps.restarts,
    }


def split_figures(s: SplitSizes) -> list[dict[str, Any]]:
    """One figure per case of ``s``."""
    return [split_figure(s, algo, every) for algo, every in s.cases]
