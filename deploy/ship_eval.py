"""``tether eval --suite/--scenarios``: plot a ship policy's path through a scenario."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from actors.scenario_eval import ScenarioResult
from envs.ship.scenarios import Scenario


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
