"""Stable-Baselines3 DDPG with the Pendulum config's networks and hyperparameters (run as a script).

``python -m deploy.bench.sb3_ddpg OUT.jsonl CAP_S`` trains until the deterministic evaluation (the same
episodes, seed and interval as ``tether train``) reaches the threshold, or ``CAP_S`` seconds pass, and
appends one JSON line per evaluation to ``OUT.jsonl``.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from numpy.typing import NDArray
from stable_baselines3 import DDPG
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.noise import NormalActionNoise

from actors.evaluate import evaluate
from deploy.bench.common import pendulum_config
from distributed.config import ExperimentConfig

RETURN_THRESHOLD = -200.0


class _NormalisedPolicy:
    """SB3's deterministic policy with the ``act`` interface of :class:`LocalPolicy` (actions in [-1, 1])."""

    def __init__(self, model: BaseAlgorithm) -> None:
        self.model = model

    def act(self, obs: NDArray[np.floating]) -> NDArray[np.float32]:
        """Deterministic actions, rescaled from the env's box to ``[-1, 1]``."""
        action, _ = self.model.predict(obs, deterministic=True)
        return self.model.policy.scale_action(action)


class _EvalEvery(BaseCallback):
    """Evaluates every ``eval_every_s`` of wall clock; stops at the threshold or the time cap."""

    def __init__(self, cfg: ExperimentConfig, out: Path, cap_s: float) -> None:
        super().__init__()
        self.cfg, self.out, self.cap_s = cfg, out, cap_s
        self.t0 = self.last = time.monotonic()

    def _on_step(self) -> bool:
        now = time.monotonic()
        if now - self.t0 >= self.cap_s:
            return False
        if now - self.last < self.cfg.run.eval_every_s:
            return True
        self.last = now
        rc = self.cfg.run
        mean = evaluate(
            self.cfg.env.id, _NormalisedPolicy(self.model), episodes=rc.eval_episodes, seed=rc.seed + 12345
        ).mean_return
        line = {"t": time.monotonic() - self.t0, "env_steps": self.num_timesteps, "eval_return": mean}
        with self.out.open("a") as f:
            f.write(json.dumps(line) + "\n")
        return mean < RETURN_THRESHOLD


def off_policy_kwargs(cfg: ExperimentConfig, act_dim: int) -> dict[str, Any]:
    """The SB3 off-policy arguments that mirror ``cfg`` (lr, replay, warm-up, batch, tau, gamma, noise),
    one gradient step per env step as our learner does."""
    a = cfg.agent
    sigma = cfg.actors.noise.sigma
    return {
        "learning_rate": a.actor_lr,
        "buffer_size": cfg.replay.capacity,
        "learning_starts": cfg.replay.min_size,
        "batch_size": a.batch_size,
        "tau": a.tau,
        "gamma": a.gamma,
        "train_freq": 1,
        "gradient_steps": 1,
        "action_noise": NormalActionNoise(np.zeros(act_dim), sigma * np.ones(act_dim)),
    }


def box_act_dim(env: gym.Env) -> int:
    """The action size of ``env``; ``TypeError`` unless its action space is a ``Box`` (as SB3's DDPG and
    TD3 need)."""
    if not isinstance(env.action_space, gym.spaces.Box):
        raise TypeError(f"SB3's DDPG and TD3 need a Box action space, not {env.action_space}")
    return env.action_space.shape[0]


def make_model(cfg: ExperimentConfig) -> DDPG:
    """SB3 DDPG mirroring ``cfg``: same MLPs, learning rate, tau, gamma, batch, noise, replay and warm-up."""
    a = cfg.agent
    if a.actor_lr != a.critic_lr or a.critic_action_layer != 0 or a.algo != "ddpg":
        raise ValueError("SB3 DDPG has one learning rate and the action at the critic's input")
    env = gym.make(cfg.env.id, **cfg.env.kwargs)
    act_dim = box_act_dim(env)
    if cfg.actors.noise.kind != "gaussian":
        raise ValueError("the SB3 baseline mirrors gaussian exploration noise only")
    return DDPG(
        "MlpPolicy",
        env,
        **off_policy_kwargs(cfg, act_dim),
        policy_kwargs={"net_arch": {"pi": list(a.actor_hidden), "qf": list(a.critic_hidden)}},
        seed=cfg.run.seed,
    )


def main(out: Path, cap_s: float) -> None:
    """Train SB3 DDPG on the Pendulum config until the threshold or ``cap_s``."""
    cfg = pendulum_config()
    model = make_model(cfg)
    with out.open("a") as f:
        f.write(json.dumps({"t": 0.0, "torch_threads": torch.get_num_threads()}) + "\n")
    model.learn(total_timesteps=10_000_000, callback=_EvalEvery(cfg, out, cap_s))


if __name__ == "__main__":
    main(Path(sys.argv[1]), float(sys.argv[2]))
