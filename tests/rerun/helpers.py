"""Shared by the rerun tests: run a real ActingLoop with a logger, read an .rrd back."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
from rerun.chunk import RrdReader

from actors.chunker import TransitionChunker
from actors.loop import ActingLoop
from actors.noise import ActionNoise, NoiseConfig
from actors.policy import LocalPolicy
from actors.rerun_log.config import RerunConfig
from actors.rerun_log.logger import RolloutLogger
from envs.factory import make_vector_env


def rollout(env_id: str, actor_id: str, cfg: RerunConfig, steps: int, num_envs: int = 2) -> RolloutLogger:
    """``steps`` steps of ``env_id`` through the real acting loop with a logger; returns it, closed."""
    env = make_vector_env(env_id, num_envs)
    obs_dim, act_dim = env.single_observation_space.shape[0], env.single_action_space.shape[0]
    rng = np.random.default_rng(0)
    logger = RolloutLogger.for_env(cfg, actor_id, env)
    loop = ActingLoop(
        env,
        LocalPolicy(obs_dim, act_dim, (16,)),
        ActionNoise(NoiseConfig(kind="gaussian", sigma=0.1), num_envs, act_dim, rng),
        TransitionChunker(num_envs, obs_dim, act_dim, gamma=0.99, n_step=1, chunk_size=8, source="sim",
                          actor_id=actor_id),
        warmup_steps=0,
        rng=rng,
        logger=logger,
    )  # fmt: skip
    loop.reset(seed=0)
    for _ in range(steps):
        loop.step()
    logger.close()
    return logger


def rows_by_entity(path: Path) -> dict[str, int]:
    """Temporal rows per entity path of an .rrd file (static rows excluded)."""
    rows: dict[str, int] = defaultdict(int)
    for chunk in RrdReader(path).stream():
        if not chunk.is_static:
            rows[chunk.entity_path] += chunk.num_rows
    return dict(rows)


def columns_by_entity(path: Path) -> dict[str, set[str]]:
    """Component column names (``Archetype:field``) and timelines per entity path, static included."""
    cols: dict[str, set[str]] = defaultdict(set)
    for chunk in RrdReader(path).stream():
        cols[chunk.entity_path] |= set(chunk.to_record_batch().schema.names)
    return dict(cols)
