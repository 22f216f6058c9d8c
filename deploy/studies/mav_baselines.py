"""The MAV reference controllers (``envs/mav/baselines.py``) scored for the results.

All are evaluated exactly as ``tether eval`` evaluates a checkpoint (``actors.evaluate``,
noise-free, same env kwargs). Run ``python -m deploy.studies.mav_baselines --json`` (string climb
sweep) or ``--free-flight`` (the PD's 10 s free-flight hold rate at 5, 10, 20 and 50 Hz).
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from actors.evaluate import EvalResult, evaluate
from envs.mav.baselines import AttitudePD, ThrottleHold, UniformRandom
from envs.mav.config import MavConfig
from envs.mav.goals import FreeFlightGoal

FREE_FLIGHT_ID = "tether/MAV-FreeFlight-v0"


def free_flight_hold(
    rates_hz: list[float], *, episodes: int, seed: int, action: dict | None = None
) -> dict[str, float]:
    """The PD's fraction of 10 s free-flight episodes held (no termination), per rate, nominal and DR, with
    ``action`` settings over the defaults (``envs.mav.config.PER_STEP_CAST``: the cast before 2026-12-18)."""
    depth = FreeFlightGoal().release_depth_m
    z_ref = MavConfig().room.anchor_m[2] - depth
    out = {}
    for hz in rates_hz:
        config = {"control_hz": hz, "action": action or {}}
        for randomise in (False, True):
            kwargs = {"config": config, "max_episode_steps": round(10 * hz), "randomise": randomise}
            pd = AttitudePD(z_ref, MavConfig.model_validate(config))
            result = evaluate(FREE_FLIGHT_ID, pd, episodes=episodes, seed=seed, env_kwargs=kwargs)
            out[f"{hz:g}hz_{'randomised' if randomise else 'nominal'}"] = result.survival_rate
    return out


def throttle_results(
    throttles: list[float], *, episodes: int, seed: int, env_id: str, env_kwargs: dict | None = None
) -> dict[float, EvalResult]:
    """The outcomes on ``env_id`` of each fixed throttle (in us), cast as ``env_kwargs`` casts actions."""
    config = MavConfig.model_validate((env_kwargs or {}).get("config", {}))
    return {
        t: evaluate(env_id, ThrottleHold(t, config), episodes=episodes, seed=seed, env_kwargs=env_kwargs)
        for t in throttles
    }


def sweep(
    throttles: list[float],
    *,
    episodes: int,
    seed: int,
    env_id: str = "tether/MAV-StringClimb-v0",
    env_kwargs: dict | None = None,
) -> dict[str, float]:
    """Mean return on ``env_id`` per fixed throttle (keys ``"throttle_<us>"``) and of the random policy."""
    held = throttle_results(throttles, episodes=episodes, seed=seed, env_id=env_id, env_kwargs=env_kwargs)
    out = {f"throttle_{t:.0f}": result.mean_return for t, result in held.items()}
    rand = evaluate(env_id, UniformRandom(seed), episodes=episodes, seed=seed, env_kwargs=env_kwargs)
    out["random"] = rand.mean_return
    return out


def main() -> None:
    """Print the throttle sweep (1100..1900 us in 50 us steps, at ``--hz``) or the free-flight hold rates."""
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", action="store_true")
    p.add_argument("--env", default="tether/MAV-StringClimb-v0", help="the throttle sweep's env")
    p.add_argument("--hz", type=float, default=5.0, help="the sweep's control rate (30 s episodes)")
    p.add_argument("--free-flight", action="store_true", help="the PD's 10 s hold rate at 5/10/20/50 Hz")
    p.add_argument("--max-tilt-deg", type=float, help="the sweep's episodes end past this tilt (the rig: 80)")
    args = p.parse_args()
    if args.free_flight:
        result = free_flight_hold([5.0, 10.0, 20.0, 50.0], episodes=args.episodes, seed=args.seed)
    else:
        throttles = list(np.arange(1100.0, 1901.0, 50.0))
        kwargs = {"config": {"control_hz": args.hz}, "max_episode_steps": round(30 * args.hz)}
        if args.max_tilt_deg is not None:
            kwargs["goal"] = {"max_tilt_deg": args.max_tilt_deg}
        result = sweep(throttles, episodes=args.episodes, seed=args.seed, env_id=args.env, env_kwargs=kwargs)
    if args.json:
        print(json.dumps(result))
        return
    for k, v in result.items():
        print(f"{k:16s} {v:8.3f}")


if __name__ == "__main__":
    main()
