"""Stable-Baselines3 DDPG on Pendulum-v1 (run as a script): with the Pendulum config's networks and
hyperparameters (like for like), or with RL-Zoo's tuned ones (``--zoo``, the peer as people run it).

``python -m deploy.bench.sb3_ddpg OUT.jsonl CAP_S [--zoo] [--set KEY=VALUE ...]`` trains until the
deterministic evaluation (the same episodes, seed and interval as ``tether train`` with the same
``--set``s) reaches the threshold, or ``CAP_S`` seconds pass, and appends one JSON line per evaluation to
``OUT.jsonl``.
"""

from __future__ import annotations

import argparse
import json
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


def zoo_model(cfg: ExperimentConfig) -> DDPG:
    """SB3 DDPG with RL-Zoo's tuned Pendulum hyperparameters (rl-baselines3-zoo ``hyperparams/ddpg.yml``:
    400-300, lr 1e-3, gamma 0.98, 200 000 replay, 10 000 random steps first, N(0, 0.1) noise, one
    episode per rollout then as many gradient steps as it had env steps); SB3's defaults otherwise."""
    env = gym.make(cfg.env.id, **cfg.env.kwargs)
    act_dim = box_act_dim(env)
    return DDPG(
        "MlpPolicy",
        env,
        learning_rate=1e-3,
        buffer_size=200_000,
        learning_starts=10_000,
        gamma=0.98,
        train_freq=(1, "episode"),
        gradient_steps=-1,
        action_noise=NormalActionNoise(np.zeros(act_dim), 0.1 * np.ones(act_dim)),
        policy_kwargs={"net_arch": [400, 300]},
        seed=cfg.run.seed,
    )


def main(argv: list[str] | None = None) -> None:
    """Train SB3 DDPG on the Pendulum config (with its ``--set``s) until the threshold or the cap."""
    p = argparse.ArgumentParser(prog="python -m deploy.bench.sb3_ddpg")
    p.add_argument("out", type=Path)
    p.add_argument("cap_s", type=float)
    p.add_argument("--zoo", action="store_true", help="RL-Zoo's tuned hyperparameters, not the config's")
    p.add_argument("--set", action="append", default=[], dest="sets", metavar="KEY=VALUE")
    args = p.parse_args(argv)
    cfg = pendulum_config(*args.sets)
    model = zoo_model(cfg) if args.zoo else make_model(cfg)
    with args.out.open("a") as f:
        f.write(json.dumps({"t": 0.0, "torch_threads": torch.get_num_threads()}) + "\n")
    model.learn(total_timesteps=10_000_000, callback=_EvalEvery(cfg, args.out, args.cap_s))


if __name__ == "__main__":
    main()
