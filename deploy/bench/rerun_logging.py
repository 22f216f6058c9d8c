"""Cost of rollout logging: the same ActingLoop run with logging off, at the defaults, and on every episode.

``python -m deploy.bench.rerun_logging [--quick] [--env ENV ...]`` prints one table. Each run covers two
full ``every_k_episodes`` cycles of env 0 (one with ``--quick``), so the default subsampling averages
out as it does in a long run.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import torch

from actors.chunker import TransitionChunker
from actors.loop import ActingLoop
from actors.noise import ActionNoise, NoiseConfig
from actors.policy import LocalPolicy
from actors.rerun_log.config import RerunConfig
from actors.rerun_log.logger import RolloutLogger
from envs.factory import make_vector_env

ENVS = {"tether/MAV-StringClimb-v0": 150, "tether/Ship-Docking-v0": 600, "Pendulum-v1": 200}  # episode steps


def _timed(logger: RolloutLogger, spent_s: list[float]) -> Callable[..., None]:
    """``logger``, adding the seconds spent inside it to ``spent_s[0]``."""

    def timed(*step: Any) -> None:
        t = time.perf_counter()
        logger(*step)
        spent_s[0] += time.perf_counter() - t

    return timed


def steps_per_s(env_id: str, num_envs: int, steps: int, cfg: RerunConfig | None) -> tuple[float, float]:
    """Env steps per second of ``steps`` loop steps logging with ``cfg`` (``None``: no logger), and the
    share of the loop's time spent inside the logger (same run, so immune to machine load)."""
    env = make_vector_env(env_id, num_envs)
    obs_dim, act_dim = env.single_observation_space.shape[0], env.single_action_space.shape[0]
    rng = np.random.default_rng(0)
    logger = None if cfg is None else RolloutLogger.for_env(cfg, "bench", env)
    in_logger = [0.0]
    loop = ActingLoop(
        env,
        LocalPolicy(obs_dim, act_dim, (256, 256)),
        ActionNoise(NoiseConfig(kind="gaussian", sigma=0.1), num_envs, act_dim, rng),
        TransitionChunker(num_envs, obs_dim, act_dim, gamma=0.99, n_step=1, chunk_size=64, source="sim",
                          actor_id="bench"),
        warmup_steps=0,
        rng=rng,
        logger=None if logger is None else _timed(logger, in_logger),
    )  # fmt: skip
    loop.reset(seed=0)
    start = time.perf_counter()
    for _ in range(steps):
        loop.step()
    elapsed = time.perf_counter() - start
    if logger is not None:
        logger.close()
    return steps * num_envs / elapsed, in_logger[0] / elapsed


def _cost(rate: float, share: float) -> str:
    return f"{rate:,.0f}, {100 * share:.2f} %"


def main(argv: list[str] | None = None) -> None:
    """Print the table: env, steps/s off, at the defaults and logging every episode, with overheads."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="one every_k cycle instead of two")
    parser.add_argument("--envs-per-actor", type=int, default=4)
    parser.add_argument("--env", action="append", choices=list(ENVS), help="only these envs (repeatable)")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    defaults = RerunConfig()
    cycles = 1 if args.quick else 2
    print(
        f"| env | loop steps | off: env steps/s | defaults (k={defaults.every_k_episodes}): env steps/s, "
        "time in logger | every episode: env steps/s, time in logger |"
    )
    print("| --- | --- | --- | --- | --- |")
    with tempfile.TemporaryDirectory() as tmp:
        for env_id in args.env or list(ENVS):
            episode_steps = ENVS[env_id]
            steps = cycles * defaults.every_k_episodes * episode_steps
            n = args.envs_per_actor
            cfg = RerunConfig(recording_id="bench", rrd_dir=tmp)
            off, _ = steps_per_s(env_id, n, steps, None)
            on = steps_per_s(env_id, n, steps, cfg)
            every = steps_per_s(env_id, n, steps, cfg.model_copy(update={"every_k_episodes": 1}))
            print(f"| {env_id} | {steps} | {off:,.0f} | {_cost(*on)} | {_cost(*every)} |")


if __name__ == "__main__":
    main()
