"""Helpers shared by the benchmark figures: a local Ray, synthetic transitions, timing, configs."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np
import ray
import torch

from deploy.config_loader import load_config
from distributed.config import ExperimentConfig
from learner.batch import TransitionBatch

MAV_DIMS = (23, 4)
TASK = "bench"


@contextmanager
def local_ray(num_cpus: int = 2) -> Iterator[None]:
    """A private local Ray for the benchmark; reuses (and leaves running) one that is already up."""
    if ray.is_initialized():
        yield
        return
    ray.init(
        address="local",
        num_cpus=num_cpus,
        include_dashboard=False,
        object_store_memory=256 * 1024**2,
        log_to_driver=False,
        namespace="bench",
    )
    try:
        yield
    finally:
        ray.shutdown()


def machine(quick: bool) -> dict[str, Any]:
    """What a figure was measured on: cores, load at the start, library versions, quick mode or not."""
    return {
        "cpus": os.cpu_count(),
        "load_avg": os.getloadavg()[0],
        "torch": torch.__version__,
        "ray": ray.__version__,
        "quick": quick,
    }


def pendulum_config(*overrides: str) -> ExperimentConfig:
    """``deploy/configs/pendulum.yaml`` with ``--set``-style overrides."""
    return load_config("pendulum", list(overrides))


def synthetic_batch(n: int, obs_dim: int, act_dim: int, seed: int = 0) -> TransitionBatch:
    """``n`` random but valid sim transitions."""
    rng = np.random.default_rng(seed)
    return TransitionBatch(
        obs=rng.standard_normal((n, obs_dim), np.float32),
        action=rng.uniform(-1, 1, (n, act_dim)).astype(np.float32),
        reward=rng.standard_normal(n, np.float32),
        next_obs=rng.standard_normal((n, obs_dim), np.float32),
        terminated=rng.random(n) < 0.01,
        truncated=np.zeros(n, bool),
        discount=np.full(n, 0.99, np.float32),
        source="sim",
        actor_id="bench",
        policy_version=np.zeros(n, np.int64),
    )


def timed(fn: Callable[[], Any], calls: int) -> float:
    """Seconds taken by ``calls`` sequential calls of ``fn``."""
    t0 = time.perf_counter()
    for _ in range(calls):
        fn()
    return time.perf_counter() - t0


def timed_pipelined(submit: Callable[[], Any], calls: int, window: int) -> float:
    """Seconds taken by ``calls`` remote calls kept ``window`` deep in flight (results fetched)."""
    t0 = time.perf_counter()
    inflight: list[Any] = []
    for _ in range(calls):
        if len(inflight) >= window:
            done, inflight = ray.wait(inflight, num_returns=1)
            ray.get(done)
        inflight.append(submit())
    ray.get(inflight)
    return time.perf_counter() - t0


def ratio_row(ours: float, baseline: float, goal: float, higher_is_better: bool = True) -> dict[str, Any]:
    """``{"ratio", "goal", "goal_met"}`` comparing ``ours`` with ``baseline``."""
    r = ours / baseline
    return {"ratio": r, "goal": goal, "goal_met": bool(r >= goal if higher_is_better else r <= goal)}
