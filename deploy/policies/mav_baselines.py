"""Reference returns for MAV string climb: fixed-throttle policies and a uniform-random policy.

A fixed-throttle policy drives both motor channels to a constant PPM and holds it (servo channels held
at their trim), evaluated exactly as ``tether eval`` evaluates a checkpoint (``actors.evaluate``,
noise-free, same env kwargs). Run ``python -m deploy.policies.mav_baselines --json``.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from numpy.typing import NDArray

from actors.evaluate import evaluate
from envs.mav.config import MavConfig
from envs.mav.layout import PPM

ENV_ID = "tether/MAV-StringClimb-v0"


class ThrottleHold:
    """Moves the motor PPM toward ``throttle_us`` as fast as the action cast allows, then holds it."""

    def __init__(self, throttle_us: float, config: MavConfig | None = None) -> None:
        action = (config or MavConfig()).action
        self.target = np.array([throttle_us, throttle_us, *action.trim_us[2:]])
        self.zeta = action.zeta_us

    def act(self, obs: NDArray[np.floating]) -> NDArray[np.float32]:
        """Actions for normalised observations (PPM at ``(obs - 1500) / 400``)."""
        ppm = 1500.0 + 400.0 * np.asarray(obs)[:, PPM]
        return np.clip((self.target - ppm) / self.zeta, -1.0, 1.0).astype(np.float32)


class UniformRandom:
    """Uniform actions in ``[-1, 1]^4`` from a seeded generator."""

    def __init__(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)

    def act(self, obs: NDArray[np.floating]) -> NDArray[np.float32]:
        """One random action per observation row."""
        return self.rng.uniform(-1.0, 1.0, (len(obs), 4)).astype(np.float32)


def sweep(
    throttles: list[float], *, episodes: int, seed: int, env_kwargs: dict | None = None
) -> dict[str, float]:
    """Mean return per fixed throttle (keys ``"throttle_<us>"``) and of the random policy."""
    out = {}
    for t in throttles:
        result = evaluate(ENV_ID, ThrottleHold(t), episodes=episodes, seed=seed, env_kwargs=env_kwargs)
        out[f"throttle_{t:.0f}"] = result.mean_return
    rand = evaluate(ENV_ID, UniformRandom(seed), episodes=episodes, seed=seed, env_kwargs=env_kwargs)
    out["random"] = rand.mean_return
    return out


def main() -> None:
    """Print the sweep (1100..1900 us in 50 us steps) as a table or JSON."""
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    result = sweep(list(np.arange(1100.0, 1901.0, 50.0)), episodes=args.episodes, seed=args.seed)
    if args.json:
        print(json.dumps(result))
        return
    for k, v in result.items():
        print(f"{k:16s} {v:8.3f}")


if __name__ == "__main__":
    main()
