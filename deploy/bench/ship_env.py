"""Throughput of the ship model and tasks: ``python -m deploy.bench.ship_env``.

Prints RK4 substeps/s for N = 1, 64, 4096 ships and for a plain one-ship Python loop (one ``container``
call chain per ship per substep), then env-steps/s of every task's vector env for N = 1, 256, 4096.
Single-threaded numpy; figures are per core.
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable

import numpy as np

from envs.factory import make_vector_env
from envs.ship import DEFAULTS
from envs.ship.container import step

X0 = np.array([7.0, 0, 0, 0, 0, 0, 0, 0, 0, 70.0])
UI = np.array([0.1, 70.0])


def _rate(work: int, run: Callable[[], object], budget_s: float) -> float:
    """``work`` units per second of ``run()``, repeated until ``budget_s`` has passed."""
    run()  # warm-up
    done, t0 = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - t0) < budget_s or done == 0:
        run()
        done += work
    return done / elapsed


def substeps_per_s(n: int, budget_s: float) -> float:
    """RK4 substeps (ship x step) per second for a batch of ``n`` ships."""
    x, ui = np.tile(X0, (n, 1)), np.tile(UI, (n, 1))
    return _rate(n * 10, lambda: [step(x, ui) for _ in range(10)], budget_s)


def scalar_loop_substeps_per_s(ships: int, budget_s: float) -> float:
    """RK4 substeps per second stepping ``ships`` single states one by one in a Python loop."""
    states = [X0.copy() for _ in range(ships)]

    def run() -> None:
        for i in range(ships):
            states[i] = step(states[i], UI)

    return _rate(ships, run, budget_s)


def env_steps_per_s(env_id: str, n: int, budget_s: float) -> float:
    """Vector-env steps (ship x control period) per second, random actions."""
    venv = make_vector_env(env_id, n)
    venv.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, (n, *venv.single_action_space.shape))
    return _rate(n, lambda: venv.step(actions), budget_s)


def main(argv: list[str] | None = None) -> None:
    """Print the benchmark table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget-s", type=float, default=1.0, help="seconds per measurement")
    args = parser.parse_args(argv)
    threads = os.environ.get("OMP_NUM_THREADS", "unset")
    print(f"numpy {np.__version__}, {os.cpu_count()} CPUs, OMP_NUM_THREADS={threads}")
    scalar = scalar_loop_substeps_per_s(16, args.budget_s)
    print(f"RK4 substeps/s  one-ship Python loop: {scalar:12,.0f}")
    for n in (1, 64, 4096):
        rate = substeps_per_s(n, args.budget_s)
        print(f"RK4 substeps/s  N={n:5d}: {rate:12,.0f}  ({rate / scalar:6.1f}x the loop)")
    for env_id in DEFAULTS:
        for n in (1, 256, 4096):
            print(f"{env_id:34s} N={n:5d}: {env_steps_per_s(env_id, n, args.budget_s):10,.0f} env-steps/s")


if __name__ == "__main__":
    main()
