"""Throughput of the batched MAV env: env-steps/s on one core (one step = 0.2 s, all substeps).

Run ``.venv/bin/python -m deploy.bench.mav_env`` (optionally ``--sizes 1 256 4096 --seconds 3``).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import envs  # noqa: F401  registers tether/MAV-*


def env_steps_per_second(num_envs: int, seconds: float, env_id: str = "tether/MAV-StringClimb-v0") -> float:
    """Measured env-steps/s of ``num_envs`` batched copies stepping random actions for ~``seconds``."""
    env = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point")
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (8, num_envs, 4)).astype(np.float32)
    env.step(actions[0])
    steps, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        env.step(actions[steps % 8])
        steps += 1
    return steps * num_envs / elapsed


def main() -> None:
    """Print env-steps/s per core for each batch size."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 256, 4096])
    parser.add_argument("--seconds", type=float, default=3.0)
    args = parser.parse_args()
    for n in args.sizes:
        rate = env_steps_per_second(n, args.seconds)
        print(f"N={n:5d}  {rate:10.0f} env-steps/s/core  ({1e3 * n / rate:8.2f} ms per batch step)")


if __name__ == "__main__":
    main()
