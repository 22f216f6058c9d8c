"""Fly a ship policy through named scenarios (one copy each, noise-free): per-scenario outcomes."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from actors.evaluate import EvalResult
from actors.rollout import Policy, Rollout, noise_free, space_box
from envs.batched import BatchedVectorEnv
from envs.factory import BoxVectorEnv, make_vector_env
from envs.ship.scenarios import Scenario
from envs.ship.state_layout import POSITION


@dataclass(frozen=True)
class ScenarioResult:
    """What ``--json`` prints per scenario. ``success``: within the goal's radius at some step (goal
    tasks), or ``survived`` (obstacle avoidance: the whole ``max_time_s`` without contact or leaving the
    map). Distances are ``None`` for a task without a goal."""

    name: str
    success: bool
    min_distance_m: float | None
    final_distance_m: float | None
    time_to_target_s: float | None
    contact: bool
    survived: bool
    episode_return: float

    def as_dict(self) -> dict[str, object]:
        """A JSON-ready dict."""
        return asdict(self)


def _ship_task(env: BoxVectorEnv) -> Any:
    """The ship task behind ``env``, read duck-typed (a :class:`~envs.frame_stack.FrameStack` forwards its
    attributes)."""
    assert isinstance(env, BatchedVectorEnv), "scenario suites fly the project's batched ship envs"
    return env.task


def run_scenarios(
    env_id: str, env_kwargs: dict, policy: Policy, scenarios: list[Scenario]
) -> tuple[list[ScenarioResult], list[np.ndarray]]:
    """Fly every scenario at once (one copy each) with the deterministic policy.

    Returns the results and each scenario's path (``(T, 2)`` north/east positions in m).
    """
    probe = make_vector_env(env_id, 1, **env_kwargs)
    period = _ship_task(probe).config.ship.control_period_s
    probe.close()
    limits = np.array([round(s.max_time_s / period) for s in scenarios])
    # each copy must live its scenario's whole max_time_s: no time-limit reset in the middle of one
    kwargs = {**env_kwargs, "max_episode_steps": int(limits.max()) + 1}
    env = make_vector_env(env_id, len(scenarios), **kwargs)
    task = _ship_task(env)
    goal = task.config.goal
    radius = np.inf if goal is None else goal.success_radius_m
    rollout = Rollout(env, noise_free(policy), space_box(env))
    rollout.reset(seed=0, options={"scenario": scenarios})
    n = len(scenarios)
    alive, contact, ended = np.ones(n, bool), np.zeros(n, bool), np.zeros(n, bool)
    min_d, final_d, returns = np.full(n, np.inf), np.full(n, np.inf), np.zeros(n)
    reached = np.full(n, np.nan)
    paths = [[task.x[i, POSITION].copy()] for i in range(n)]
    for step in range(1, int(limits.max()) + 1):
        s = rollout.step()
        returns += np.where(alive, s.reward, 0.0)
        ended |= alive & s.terminated
        terminated = s.done  # either way that copy's scenario is over
        d = np.asarray(s.info.get("distance_m", np.full(n, np.inf)))
        min_d = np.where(alive, np.minimum(min_d, d), min_d)
        final_d = np.where(alive, d, final_d)
        reached = np.where(alive & np.isnan(reached) & (d < radius), step * period, reached)
        contact |= alive & np.asarray(s.info.get("contact", np.zeros(n, bool)))
        for i in np.flatnonzero(alive & ~terminated):
            paths[i].append(task.x[i, POSITION].copy())
        alive &= ~terminated & (step < limits)
        if not alive.any():
            break
    env.close()
    results = [
        ScenarioResult(
            name=s.name,
            success=bool(~ended[i] if goal is None else min_d[i] < radius),
            min_distance_m=None if goal is None else float(min_d[i]),
            final_distance_m=None if goal is None else float(final_d[i]),
            time_to_target_s=None if np.isnan(reached[i]) else float(reached[i]),
            contact=bool(contact[i]),
            survived=bool(~ended[i]),
            episode_return=float(returns[i]),
        )
        for i, s in enumerate(scenarios)
    ]
    return results, [np.array(p) for p in paths]


def as_eval_result(results: list[ScenarioResult]) -> EvalResult:
    """The scenarios' outcomes as one evaluation (an episode per scenario)."""
    return EvalResult(
        returns=[r.episode_return for r in results],
        success=[r.success for r in results],
        survived=[r.survived for r in results],
    )
