"""The ship reference controllers (``envs/ship/baselines.py``) scored for the results.

Scored with the same scenario runner as ``tether eval --scenarios`` (``actors.scenario_eval.run_scenarios``)
under a shipped policy's env kwargs. Run ``python -m deploy.studies.ship_baselines CONFIG SCENARIOS``,
e.g. ``deploy/configs/ship_docking.yaml envs/ship/suites/ship_piers200.json``.
``python -m deploy.studies.ship_baselines CHECKPOINT SCENARIOS --misses`` instead asks, for each
scenario the checkpoint misses, which opening manoeuvres (a held rudder for a while, then the policy)
pass it: a miss that no manoeuvre passes may be one that no policy can pass.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from actors.policy import LocalPolicy
from actors.scenario_eval import run_scenarios
from deploy.config_loader import load_config
from distributed.checkpoints import load_policy
from envs.batched import inner_task
from envs.factory import make_vector_env
from envs.ship import ShipTask, ShipTaskConfig
from envs.ship.baselines import HoldRudder, Policy, RudderThenPolicy, SteerToTarget
from envs.ship.scenarios import Scenario, load_scenarios

OPENING_RUDDERS = (-1.0, -0.5, 0.5, 1.0)
OPENING_SECONDS = (30.0, 60.0, 120.0, 240.0, 600.0)


def ship_config(env_id: str, env_kwargs: dict) -> ShipTaskConfig:
    """The ship task config that ``env_id`` builds from ``env_kwargs`` (``TypeError`` for a non-ship env)."""
    probe = make_vector_env(env_id, 1, **env_kwargs)
    try:
        task = inner_task(probe)
    finally:
        probe.close()
    if not isinstance(task, ShipTask):
        raise TypeError(f"{env_id} is not a ship task (its task is a {type(task).__name__})")
    return task.config


def passing_openings(
    env_id: str, env_kwargs: dict, policy: LocalPolicy, suite: list[Scenario]
) -> dict[str, list[tuple[float, float]]]:
    """For each scenario ``policy`` fails: the (rudder, seconds) openings after which it passes."""
    results, _ = run_scenarios(env_id, env_kwargs, policy, suite)
    missed = [s for s, r in zip(suite, results, strict=True) if not r.success]
    period = ship_config(env_id, env_kwargs).ship.control_period_s
    openings = [(r, t) for r in OPENING_RUDDERS for t in OPENING_SECONDS]
    tried = [(s, o) for s in missed for o in openings]
    if not tried:
        return {}
    rudders = np.array([o[0] for _, o in tried])
    steps = np.array([round(o[1] / period) for _, o in tried])
    outcomes, _ = run_scenarios(
        env_id, env_kwargs, RudderThenPolicy(rudders, steps, policy), [s for s, _ in tried]
    )
    passing: dict[str, list[tuple[float, float]]] = {s.name: [] for s in missed}
    for (scenario, opening), outcome in zip(tried, outcomes, strict=True):
        if outcome.success:
            passing[scenario.name].append(opening)
    return passing


def reference_policies(env_id: str, env_kwargs: dict) -> dict[str, Policy]:
    """The ship's reference policies for ``env_id``: straight, full rudder, and steering at the target
    where the task has one."""
    policies: dict[str, Policy] = {"straight": HoldRudder(0.0), "full_rudder": HoldRudder(1.0)}
    if ship_config(env_id, env_kwargs).goal is not None:
        policies["steer_to_target"] = SteerToTarget()
    return policies


def score(config: str, scenarios: str) -> dict[str, int]:
    """Successes of each reference policy on ``scenarios`` under ``config``'s env."""
    cfg = load_config(config)
    suite = load_scenarios(scenarios)
    out = {}
    for name, policy in reference_policies(cfg.env.id, cfg.env.kwargs).items():
        results, _ = run_scenarios(cfg.env.id, cfg.env.kwargs, policy, suite)
        out[name] = sum(r.success for r in results)
    return {"scenarios": len(suite), **out}


def main() -> None:
    """Print the successes of every reference policy as JSON."""
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("source", help="a config (reference policies) or, with --misses, a checkpoint directory")
    p.add_argument("scenarios")
    p.add_argument("--misses", action="store_true", help="which openings pass the checkpoint's misses")
    args = p.parse_args()
    if not args.misses:
        print(json.dumps(score(args.source, args.scenarios)))
        return
    policy, cfg, name = load_policy(Path(args.source))
    task = next(t for t in cfg.all_tasks() if t.task_name == name)
    passing = passing_openings(task.env.id, task.env.kwargs, policy, load_scenarios(args.scenarios))
    print(
        json.dumps(
            {"misses": len(passing), "passable": sum(bool(v) for v in passing.values()), "openings": passing}
        )
    )


if __name__ == "__main__":
    main()
