"""``tether eval --suite/--scenarios``: run a ship policy through named scenarios, report and plot them."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from actors.loop import to_env_action
from actors.policy import LocalPolicy
from envs.factory import make_vector_env
from envs.ship.scenarios import Scenario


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

    def as_dict(self) -> dict[str, object]:
        """A JSON-ready dict."""
        return asdict(self)


def run_scenarios(
    env_id: str, env_kwargs: dict, policy: LocalPolicy, scenarios: list[Scenario]
) -> tuple[list[ScenarioResult], list[np.ndarray]]:
    """Fly every scenario at once (one copy each) with the deterministic policy.

    Returns the results and each scenario's path (``(T, 2)`` north/east positions in m).
    """
    probe = make_vector_env(env_id, 1, **env_kwargs)
    period = probe.task.config.ship.control_period_s
    probe.close()
    limits = np.array([round(s.max_time_s / period) for s in scenarios])
    # each copy must live its scenario's whole max_time_s: no time-limit reset in the middle of one
    kwargs = {**env_kwargs, "max_episode_steps": int(limits.max()) + 1}
    env = make_vector_env(env_id, len(scenarios), **kwargs)
    task = env.task
    goal = task.config.goal
    radius = np.inf if goal is None else goal.success_radius_m
    low, high = env.single_action_space.low, env.single_action_space.high
    obs, _ = env.reset(seed=0, options={"scenario": scenarios})
    n = len(scenarios)
    alive, contact, ended = np.ones(n, bool), np.zeros(n, bool), np.zeros(n, bool)
    min_d, final_d = np.full(n, np.inf), np.full(n, np.inf)
    reached = np.full(n, np.nan)
    paths = [[task.x[i, 3:5].copy()] for i in range(n)]
    for step in range(1, int(limits.max()) + 1):
        obs, _, terminated, truncated, info = env.step(to_env_action(policy.act(obs), low, high))
        ended |= alive & terminated
        terminated = terminated | truncated  # either way that copy's scenario is over
        d = np.asarray(info.get("distance_m", np.full(n, np.inf)))
        min_d = np.where(alive, np.minimum(min_d, d), min_d)
        final_d = np.where(alive, d, final_d)
        reached = np.where(alive & np.isnan(reached) & (d < radius), step * period, reached)
        contact |= alive & np.asarray(info.get("contact", np.zeros(n, bool)))
        for i in np.flatnonzero(alive & ~terminated):
            paths[i].append(task.x[i, 3:5].copy())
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
        )
        for i, s in enumerate(scenarios)
    ]
    return results, [np.array(p) for p in paths]


def plot_scenario(path: np.ndarray, scenario: Scenario, result: ScenarioResult, out: Path) -> Path:
    """Write a PNG of one trajectory (east to the right, north up), its target and docks."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 5))
    ax.plot(path[:, 1], path[:, 0], lw=1.5, label="ship")
    ax.plot(scenario.start.y, scenario.start.x, "go", label="start")
    ax.add_patch(plt.Circle((scenario.target.y, scenario.target.x), 100.0, color="r", alpha=0.3))
    ax.plot(scenario.target.y, scenario.target.x, "r*", ms=12, label="target")
    for x1, y1, x2, y2 in scenario.obstacles:
        ax.plot([y1, y2], [x1, x2], "k-", lw=3)
    verdict = "success" if result.success else "miss"
    if result.min_distance_m is not None:
        verdict += f", min {result.min_distance_m:.0f} m"
    if result.contact:
        verdict += ", contact"
    ax.set(xlabel="east y [m]", ylabel="north x [m]", aspect="equal", title=f"{scenario.name}: {verdict}")
    ax.legend(loc="best", fontsize=8)
    out.mkdir(parents=True, exist_ok=True)
    file = out / f"{scenario.name}.png"
    fig.savefig(file, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return file
