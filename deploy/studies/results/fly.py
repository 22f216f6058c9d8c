"""Fly one planned row: each of its policies and its baselines on the row's test episodes or scenarios."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from actors.evaluate import EvalResult, evaluate
from actors.scenario_eval import as_eval_result, run_scenarios
from deploy.config_loader import merge_trees
from deploy.evaluate_checkpoint import load_policy
from deploy.studies.mav_baselines import throttle_results
from deploy.studies.results.plan import Row
from deploy.studies.ship_baselines import reference_policies
from envs.mav.baselines import AttitudePD, UniformRandom
from envs.mav.config import MavConfig
from envs.ship.baselines import Policy
from envs.ship.scenarios import Scenario, layout_scenarios, random_scenarios, suite

POLICIES = Path(__file__).resolve().parents[2] / "policies"


@dataclass(frozen=True)
class Flights:
    """A row's outcomes: per policy folder, per baseline, and the throttle that was the best fixed one."""

    policies: dict[str, EvalResult]
    training_seeds: dict[str, int]
    baselines: dict[str, EvalResult]
    best_throttle_us: float | None


def scenarios(row: Row, episodes: int) -> list[Scenario]:
    """The row's ship scenarios: ``episodes`` drawn with its seed (the fixed ship-seed suite whole)."""
    kind, seed = row.test.suite, row.test.seed
    if kind == "ship-seed":
        return suite("ship-seed")
    assert seed is not None
    if kind == "random":
        return random_scenarios(episodes, seed)
    return layout_scenarios(episodes, seed, **({"layouts": ("piers",)} if kind == "piers" else {}))


def figure(result: EvalResult, metric: str) -> float:
    """The row's figure of one set of outcomes."""
    value = getattr(result, metric)
    assert value is not None, f"{metric}: the env reports none"
    return float(value)


def fly_row(row: Row, *, episodes: int, throttles_us: list[float]) -> Flights:
    """Fly ``row`` on ``episodes`` test episodes (its plan's count, or fewer for ``--quick``)."""
    loaded = {folder: load_policy(POLICIES / folder) for folder in row.policies}
    first = next(iter(loaded.values()))
    task = next(t for t in first[1].all_tasks() if t.task_name == first[2])
    env_id, kwargs = task.env.id, merge_trees(task.env.kwargs, row.env_overrides)
    seed = row.test.seed if row.test.seed is not None else 0
    if row.test.suite is not None:
        suite_ = scenarios(row, episodes)

        def fly(policy: Policy) -> EvalResult:
            return as_eval_result(run_scenarios(env_id, kwargs, policy, suite_)[0])  # type: ignore[arg-type]

        act_dim = 1
    else:

        def fly(policy: Policy) -> EvalResult:
            return evaluate(env_id, policy, episodes=episodes, seed=seed, env_kwargs=kwargs)  # type: ignore[arg-type]

        act_dim = 4
    baselines: dict[str, EvalResult] = {}
    best: float | None = None
    makers: dict[str, Callable[[], Policy]] = {"random": lambda: UniformRandom(seed, act_dim)}
    if row.test.suite is not None:
        makers |= {k: (lambda p=p: p) for k, p in reference_policies(env_id, kwargs).items()}
    if row.pd_height_m is not None:
        height = row.pd_height_m
        makers["attitude_pd"] = lambda: AttitudePD(height, MavConfig.model_validate(kwargs.get("config", {})))
    for name in row.baselines:
        if name == "best_fixed_throttle":
            held = throttle_results(
                throttles_us, episodes=episodes, seed=seed, env_id=env_id, env_kwargs=kwargs
            )
            best = max(held, key=lambda t: figure(held[t], row.metric))
            baselines[name] = held[best]
        else:
            baselines[name] = fly(makers[name]())
    return Flights(
        policies={folder: fly(policy) for folder, (policy, _, _) in loaded.items()},  # type: ignore[arg-type]
        training_seeds={folder: cfg.run.seed for folder, (_, cfg, _) in loaded.items()},
        baselines=baselines,
        best_throttle_us=best,
    )
