"""Deterministic evaluation: run the policy without noise for a number of episodes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from actors.rollout import Policy, Rollout, noise_free, space_box
from envs.factory import make_vector_env


@dataclass(frozen=True)
class EvalResult:
    """Per-episode outcomes of one evaluation.

    ``success``: the env's own ``info["success"]`` was true at some step of the episode (``None`` when
    the env reports no success, e.g. Pendulum). ``survived``: the episode ran to its time limit rather
    than being terminated (ship: no contact and still on the map; MAV: no crash, free flight held).
    """

    returns: list[float]
    success: list[bool] | None
    survived: list[bool]

    @property
    def mean_return(self) -> float:
        """Mean undiscounted return."""
        return float(np.mean(self.returns))

    @property
    def success_rate(self) -> float | None:
        """Fraction of episodes that succeeded, or ``None`` when the env reports no success."""
        return None if self.success is None else float(np.mean(self.success))

    @property
    def survival_rate(self) -> float:
        """Fraction of episodes that reached their time limit."""
        return float(np.mean(self.survived))


def evaluate(
    env_id: str, policy: Policy, *, episodes: int, seed: int, env_kwargs: dict | None = None
) -> EvalResult:
    """Run ``episodes`` noise-free episodes (one per parallel env) and report their outcomes."""
    env = make_vector_env(env_id, episodes, **(env_kwargs or {}))
    try:
        rollout = Rollout(env, noise_free(policy), space_box(env))
        rollout.reset(seed=seed)
        returns = np.zeros(episodes)
        running = np.ones(episodes, bool)
        survived = np.zeros(episodes, bool)
        success: np.ndarray | None = None
        while running.any():
            s = rollout.step()
            returns += np.where(running, s.reward, 0.0)
            if "success" in s.info:
                hit = running & np.asarray(s.info["success"], bool)
                success = hit if success is None else success | hit
            survived |= running & s.truncated & ~s.terminated
            running &= ~s.done
        return EvalResult(returns.tolist(), None if success is None else success.tolist(), survived.tolist())
    finally:
        env.close()
