"""Figure 3: env steps/s of 1 and 2 sim actors on Ray vs the same acting loop in-process."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import ray

from deploy.bench.common import pendulum_config
from distributed.actor_ports import LocalShardSink, LocalWeightSource, RayShardSink, RayWeightSource
from distributed.config import TaskConfig
from distributed.replay_config import ReplayConfig
from distributed.shard import ReplayShard
from distributed.sim_actor import RemoteSimActor, SimActor
from distributed.weights import WeightStore
from envs.factory import make_vector_env

SHIP = "tether/Ship-PathPlanning-v0"


@dataclass(frozen=True)
class ActingSizes:
    """How long the acting figure runs each configuration."""

    seconds: float
    envs: tuple[tuple[str, int], ...] = (("Pendulum-v1", 2),)  # (env id, envs per actor)


def _task(env_id: str, envs_per_actor: int) -> TaskConfig:
    """The Pendulum config's task on ``env_id``; no warm-up, so every step runs the policy."""
    cfg = pendulum_config(
        f"env.id={env_id}", f"actors.envs_per_actor={envs_per_actor}", "actors.warmup_steps=0"
    )
    return cfg.all_tasks()[0]


def _shard_args(task: TaskConfig) -> tuple[dict[str, tuple[int, ...]], ReplayConfig]:
    env = make_vector_env(task.env.id, 1, **task.env.kwargs)
    dims = env.single_observation_space.shape[0], env.single_action_space.shape[0]
    env.close()
    rc = pendulum_config("replay.samples_per_insert=null", "replay.persist=false").replay
    return {task.task_name: dims}, rc


def local_steps_per_s(task: TaskConfig, seconds: float) -> float:
    """The acting loop and its replay inserts in this process (the one-process baseline)."""
    sink = LocalShardSink(ReplayShard(*_shard_args(task)), task.task_name)
    actor = SimActor(task, "local-0", sink, LocalWeightSource(WeightStore(), task.task_name), seed=0)
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        actor.step()
    return actor.loop.env_steps / (time.perf_counter() - t0)


def ray_steps_per_s(task: TaskConfig, num_actors: int, seconds: float) -> float:
    """Total env steps/s of ``num_actors`` sim actors inserting into one Ray replay shard."""
    # Ray actor handles: Ray's stubs type their methods as plain callables (no .remote) and .options(...)
    # .remote(...) as a handle or the class itself
    shard: Any = ray.remote(ReplayShard).options(num_cpus=0).remote(*_shard_args(task))
    store: Any = ray.remote(WeightStore).options(num_cpus=0).remote()
    actors: list[Any] = [
        RemoteSimActor.options(num_cpus=task.actors.cpus_per_actor).remote(
            task,
            f"bench-{i}",
            RayShardSink(shard, task.task_name, task.actors.max_inflight_inserts),
            RayWeightSource(store, task.task_name),
            seed=i,
        )
        for i in range(num_actors)
    ]
    try:
        ray.get([a.__ray_ready__.remote() for a in actors])  # constructed (env made, torch imported)
        t0 = time.perf_counter()
        steps = ray.get([a.run.remote(max_seconds=seconds) for a in actors])
        return sum(steps) / (time.perf_counter() - t0)
    finally:
        for handle in (*actors, shard, store):
            ray.kill(handle)


def acting(s: ActingSizes) -> dict[str, Any]:
    """Env steps/s per env: in-process, 1 Ray sim actor, 2 Ray sim actors."""
    out: dict[str, Any] = {}
    for env_id, n in s.envs:
        task = _task(env_id, n)
        before = local_steps_per_s(task, s.seconds)
        ray_1, ray_2 = (ray_steps_per_s(task, k, s.seconds) for k in (1, 2))
        out[env_id] = {
            "envs_per_actor": n,
            # best of a run before and one after the Ray runs: the driver's share of a busy box varies
            "local_per_s": max(before, local_steps_per_s(task, s.seconds)),
            "ray_1_actor_per_s": ray_1,
            "ray_2_actors_per_s": ray_2,
        }
    return out
