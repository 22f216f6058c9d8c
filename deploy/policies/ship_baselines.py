"""Reference policies for the ship results: a held rudder and steering straight at the target.

Scored with the same scenario runner as ``tether eval --scenarios`` (``actors.scenario_eval.run_scenarios``)
under a shipped policy's env kwargs. Run ``python -m deploy.policies.ship_baselines CONFIG SCENARIOS``,
e.g. ``deploy/configs/ship_docking.yaml deploy/policies/scenarios/ship_piers200.json``.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from numpy.typing import NDArray

from actors.scenario_eval import run_scenarios
from deploy.config_loader import load_config
from envs.factory import make_vector_env
from envs.ship.scenarios import load_scenarios


class HoldRudder:
    """The same rudder command (in [-1, 1]) at every step."""

    def __init__(self, rudder: float) -> None:
        self.rudder = rudder

    def act(self, obs: NDArray[np.floating]) -> NDArray[np.float32]:
        """One action per observation row."""
        return np.full((len(obs), 1), self.rudder, np.float32)


class SteerToTarget:
    """Rudder proportional to the heading error to the target (``psi_err``, obs column 3), saturated."""

    def __init__(self, gain: float = 4.0) -> None:
        self.gain = gain

    def act(self, obs: NDArray[np.floating]) -> NDArray[np.float32]:
        """One action per observation row (the goal tasks' observation layout)."""
        return np.clip(self.gain * np.asarray(obs)[:, 3:4], -1.0, 1.0).astype(np.float32)


def score(config: str, scenarios: str) -> dict[str, int]:
    """Successes of each reference policy on ``scenarios`` under ``config``'s env."""
    cfg = load_config(config)
    suite = load_scenarios(scenarios)
    policies: dict[str, object] = {"straight": HoldRudder(0.0), "full_rudder": HoldRudder(1.0)}
    probe = make_vector_env(cfg.env.id, 1, **cfg.env.kwargs)
    has_goal = probe.task.config.goal is not None
    probe.close()
    if has_goal:
        policies["steer_to_target"] = SteerToTarget()
    out = {}
    for name, policy in policies.items():
        results, _ = run_scenarios(cfg.env.id, cfg.env.kwargs, policy, suite)  # type: ignore[arg-type]
        out[name] = sum(r.success for r in results)
    return {"scenarios": len(suite), **out}


def main() -> None:
    """Print the successes of every reference policy as JSON."""
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("config")
    p.add_argument("scenarios")
    args = p.parse_args()
    print(json.dumps(score(args.config, args.scenarios)))


if __name__ == "__main__":
    main()
