"""Stable-Baselines3 TD3 on ``tether/Ship-PathPlanning-v0`` (the peer run of issue 7).

The env comes from ``gym.make`` unchanged, with the env kwargs and the TD3 hyperparameters of a tether
config (``deploy/configs/ship_path_planning.yaml``), and the trained model is scored with the same
scenario runner as ``tether eval --scenarios``. Run::

    python -m deploy.studies.sb3_ship --steps 40000 --out runs/sb3_ship
    python -m deploy.studies.sb3_ship --score runs/sb3_ship/model_10000_steps.zip

Training saves ``OUT/model_<n>_steps.zip`` every ``--save-every`` steps, so a run cut short can be scored.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TYPE_CHECKING

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

import envs  # noqa: F401  (registers tether/*)
from actors.scenario_eval import run_scenarios
from deploy.config_loader import load_config
from envs.ship.scenarios import load_scenarios, suite

if TYPE_CHECKING:  # stable_baselines3 is imported only where a model is trained or loaded
    from stable_baselines3 import TD3
    from stable_baselines3.common.base_class import BaseAlgorithm

DEFAULT_CONFIG = "deploy/configs/ship_path_planning.yaml"
RANDOM_SUITE = "envs/ship/suites/ship_random200.json"


class SB3Policy:
    """``act(obs)`` over a batch, deterministic, as the scenario runner expects."""

    def __init__(self, model: BaseAlgorithm) -> None:
        self.model = model

    def act(self, obs: NDArray[np.floating]) -> NDArray[np.float32]:
        """The model's deterministic actions for a batch of observations."""
        action, _ = self.model.predict(np.asarray(obs, np.float32), deterministic=True)
        return np.asarray(action, np.float32)


def train(config_path: str, steps: int, seed: int, out: Path, save_every: int) -> TD3:
    """Train TD3 for ``steps`` env steps, saving the model every ``save_every`` steps; returns it."""
    from stable_baselines3 import TD3
    from stable_baselines3.common.callbacks import CheckpointCallback
    from stable_baselines3.common.monitor import Monitor

    from deploy.bench.sb3_ddpg import box_act_dim, off_policy_kwargs

    cfg = load_config(config_path)
    agent, kwargs = cfg.agent, dict(cfg.env.kwargs)
    env = Monitor(gym.make(cfg.env.id, **kwargs), str(out / "monitor"))
    model = TD3(
        "MlpPolicy",
        env,
        **off_policy_kwargs(cfg, box_act_dim(env)),
        policy_delay=agent.policy_delay,
        target_policy_noise=agent.target_noise,
        target_noise_clip=agent.target_noise_clip,
        n_steps=agent.n_step,
        policy_kwargs={"net_arch": list(agent.actor_hidden)},
        seed=seed,
        device="cpu",
    )
    model.learn(total_timesteps=steps, callback=CheckpointCallback(save_every, str(out), "model"))
    model.save(out / "model")
    return model


def score(model: BaseAlgorithm, env_id: str, kwargs: dict) -> dict[str, float]:
    """Success rates on ``ship-seed`` and on the shipped 200-target random suite."""
    policy = SB3Policy(model)
    out = {}
    for name, scenarios in (("ship-seed", suite("ship-seed")), ("random200", load_scenarios(RANDOM_SUITE))):
        results, _ = run_scenarios(env_id, kwargs, policy, scenarios)
        out[name] = float(np.mean([r.success for r in results]))
    return out


def main() -> None:
    """Train (``--steps``, saving ``OUT/model.zip``) or load (``--score``), then print the success rates."""
    from stable_baselines3 import TD3

    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--config", default=DEFAULT_CONFIG)
    p.add_argument("--steps", type=int)
    p.add_argument("--save-every", type=int, default=5000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=Path("runs/sb3_ship"))
    p.add_argument("--score", type=Path, help="score this saved model instead of training")
    args = p.parse_args()
    cfg = load_config(args.config)
    if args.score is not None:
        model = TD3.load(args.score, device="cpu")
    else:
        args.out.mkdir(parents=True, exist_ok=True)
        model = train(args.config, args.steps, args.seed, args.out, args.save_every)
    result = {"steps": int(model.num_timesteps), **score(model, cfg.env.id, dict(cfg.env.kwargs))}
    print(json.dumps(result))


if __name__ == "__main__":
    main()
