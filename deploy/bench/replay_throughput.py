"""Figure 1: replay insert and sample throughput through Ray vs the same :class:`ReplayShard` in-process."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import ray

from deploy.bench.common import MAV_DIMS, TASK, ratio_row, synthetic_batch, timed, timed_pipelined
from distributed.replay_client import ReplayClient
from distributed.replay_config import ReplayConfig
from distributed.shard import ReplayShard

SAMPLE_GOAL = 0.5


@dataclass(frozen=True)
class ReplaySizes:
    """How much work the replay figure does."""

    insert_calls: int
    sample_calls: int
    chunk: int = 64  # rows per insert call (the actors' default chunk_size)
    batch: int = 128  # rows per sample call (the Pendulum learner's batch)
    window: int = 4  # calls in flight (the sim actors' max_inflight_inserts)
    prefetch: int = 4  # batches per round trip, as the learner's ReplayClient asks (learner.prefetch_batches)
    capacity: int = 100_000


def _config(capacity: int) -> ReplayConfig:
    return ReplayConfig(capacity=capacity, min_size=1, samples_per_insert=None, persist=False)


def _measure(shard: Any, call: Any, s: ReplaySizes) -> tuple[float, float]:
    """(insert rows/s, sample rows/s) with ``call(method, *args)`` invoking ``shard.method``."""
    batch = synthetic_batch(s.chunk, *MAV_DIMS)
    insert_s = call("insert", TASK, batch, calls=s.insert_calls)
    sample_s = call("sample", TASK, s.batch, calls=s.sample_calls)
    return s.insert_calls * s.chunk / insert_s, s.sample_calls * s.batch / sample_s


def replay_throughput(s: ReplaySizes) -> dict[str, Any]:
    """Transitions/s inserted and sampled, through a Ray shard actor (pipelined) and in-process."""
    specs: dict[str, tuple[int, ...]] = {TASK: MAV_DIMS}
    local = ReplayShard(specs, _config(s.capacity))
    local_insert, local_sample = _measure(
        local, lambda m, *a, calls: timed(lambda: getattr(local, m)(*a), calls), s
    )
    # a Ray actor handle: Ray's stubs type its methods as plain callables (no .remote)
    remote: Any = ray.remote(ReplayShard).options(num_cpus=0).remote(specs, _config(s.capacity))
    ray.get(remote.counts.remote())  # started

    def call_remote(m: str, *a: Any, calls: int) -> float:
        return timed_pipelined(lambda: getattr(remote, m).remote(*a), calls, s.window)

    try:
        ray_insert, single_sample = _measure(remote, call_remote, s)
        floor_s = timed_pipelined(remote.counts.remote, s.sample_calls, s.window)
        client = ReplayClient([remote], _config(s.capacity), timeout_s=60, prefetch=s.prefetch)
        client.refresh()
        client_s = timed(lambda: client.next_batch(TASK, s.batch), s.sample_calls)
        ray_sample = s.sample_calls * s.batch / client_s
    finally:
        ray.kill(remote)
    return {
        "obs_dim": MAV_DIMS[0],
        "act_dim": MAV_DIMS[1],
        "insert_chunk": s.chunk,
        "sample_batch": s.batch,
        "calls_in_flight": s.window,
        "call_floor_ms": 1e3 * floor_s / s.sample_calls,
        "insert_ray_per_s": ray_insert,
        "insert_local_per_s": local_insert,
        "insert_ratio": ray_insert / local_insert,
        "sample_single_call_per_s": single_sample,
        "sample_prefetch": s.prefetch,
        "sample_ray_per_s": ray_sample,
        "sample_local_per_s": local_sample,
        **{f"sample_{k}": v for k, v in ratio_row(ray_sample, local_sample, SAMPLE_GOAL).items()},
    }
