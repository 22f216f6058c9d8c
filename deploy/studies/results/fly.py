"""Fly one planned row: each of its policies and its baselines on the row's test episodes or scenarios."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from actors.evaluate import EvalResult, evaluate
from actors.scenario_eval import as_eval_result, run_scenarios
from deploy.studies.mav_baselines import throttle_results
from deploy.studies.results.plan import Row
from deploy.studies.ship_baselines import reference_policies
from distributed.checkpoints import load_policy
from envs.factory import make_vector_env
from envs.mav.baselines import AttitudePD, UniformRandom
from envs.mav.config import MavConfig
from envs.ship.baselines import Policy
from envs.ship.scenarios import Scenario, layout_scenarios, random_scenarios, suite, unseen_layout_scenarios
from envs.trees import merge_trees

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
    if kind == "piers":
        return layout_scenarios(episodes, seed, layouts=("piers",))
    if kind == "unseen":
        return unseen_layout_scenarios(episodes, seed)
    return layout_scenarios(episodes, seed)


def figure(result: EvalResult, metric: str) -> float:
    """The row's figure of one set of outcomes."""
    value = getattr(result, metric)
    assert value is not None, f"{metric}: the env reports none"
    return float(value)


@dataclass(frozen=True)
class Setting:
    """Where a row flies: the env, its kwargs (the first policy's, with the row's overrides), the test seed
    and the shipped policies (folder -> policy, training seed)."""

    row: Row
    env_id: str
    kwargs: dict
    seed: int
    policies: dict[str, tuple[Policy, int]]

    def fly(self, policy: Policy, episodes: int) -> EvalResult:
        """``policy``'s outcomes on the row's test episodes or scenarios."""
        if self.row.test.suite is None:
            return evaluate(self.env_id, policy, episodes=episodes, seed=self.seed, env_kwargs=self.kwargs)
        results, _ = run_scenarios(self.env_id, self.kwargs, policy, scenarios(self.row, episodes))
        return as_eval_result(results)


def setting(row: Row) -> Setting:
    """Load the row's shipped policies and its env."""
    loaded = {folder: load_policy(POLICIES / folder) for folder in row.policies}
    _, cfg, name = next(iter(loaded.values()))
    task = next(t for t in cfg.all_tasks() if t.task_name == name)
    return Setting(
        row=row,
        env_id=task.env.id,
        kwargs=merge_trees(task.env.kwargs, row.env_overrides),
        seed=row.test.seed if row.test.seed is not None else 0,
        policies={folder: (policy, c.run.seed) for folder, (policy, c, _) in loaded.items()},
    )


def fly_policies(where: Setting, episodes: int) -> dict[str, EvalResult]:
    """Each shipped policy's outcomes on the row's test draw."""
    return {folder: where.fly(policy, episodes) for folder, (policy, _) in where.policies.items()}


def fly_folder(row: Row, folder: str, episodes: int) -> EvalResult:
    """One shipped policy folder of ``row`` on the row's test draw, in a process of its own (one torch
    thread, as every actor)."""
    import torch

    torch.set_num_threads(1)
    where = setting(row)
    return where.fly(where.policies[folder][0], episodes)


def _given(policy: Policy) -> Callable[[], Policy]:
    """A maker of an already built ``policy``."""
    return lambda: policy


def fly_row(row: Row, *, episodes: int, throttles_us: list[float]) -> Flights:
    """Fly ``row``'s policies and baselines on ``episodes`` test episodes (its plan's count, or fewer for
    ``--quick``)."""
    where = setting(row)
    ship = row.test.suite is not None
    probe = make_vector_env(where.env_id, 1, **where.kwargs)
    act_dim = int(probe.single_action_space.shape[0])  # the ship's rudder (and shaft), the MAV's 4 channels
    probe.close()
    makers: dict[str, Callable[[], Policy]] = {"random": lambda: UniformRandom(where.seed, act_dim)}
    if ship:
        makers |= {k: _given(p) for k, p in reference_policies(where.env_id, where.kwargs).items()}
    if row.pd_height_m is not None:
        height, config = row.pd_height_m, MavConfig.model_validate(where.kwargs.get("config", {}))
        makers["attitude_pd"] = lambda: AttitudePD(height, config)
    baselines: dict[str, EvalResult] = {}
    best: float | None = None
    for name in row.baselines:
        if name == "best_fixed_throttle":
            held = throttle_results(
                throttles_us, episodes=episodes, seed=where.seed, env_id=where.env_id, env_kwargs=where.kwargs
            )
            best = max(held, key=lambda t: figure(held[t], row.metric))
            baselines[name] = held[best]
        else:
            baselines[name] = where.fly(makers[name](), episodes)
    return Flights(
        policies=fly_policies(where, episodes),
        training_seeds={folder: seed for folder, (_, seed) in where.policies.items()},
        baselines=baselines,
        best_throttle_us=best,
    )
