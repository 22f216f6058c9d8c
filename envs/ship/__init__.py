"""Container-ship environments: the MSS 4-DOF ``container.m`` model and three tasks built on it.

Importing this package registers ``tether/Ship-PathPlanning-v0``, ``tether/Ship-ObstacleAvoidance-v0``
and ``tether/Ship-Docking-v0`` (single and native vector entry points, see ``envs.batched``).
Keyword arguments: ``config=`` (a :class:`ShipTaskConfig` or a dict merged onto the task's defaults)
and/or top-level config fields (``ship=``, ``goal=``, ``obstacles=``, ``weights=``).
"""

from __future__ import annotations

from functools import partial
from typing import Any

from envs.batched import register_task
from envs.ship.config import GoalConfig, ObstacleConfig, ShipTaskConfig
from envs.ship.tasks import ShipTask
from envs.trees import merge_trees

DEFAULTS = {
    "tether/Ship-PathPlanning-v0": ShipTaskConfig(goal=GoalConfig()),
    "tether/Ship-ObstacleAvoidance-v0": ShipTaskConfig(obstacles=ObstacleConfig()),
    "tether/Ship-Docking-v0": ShipTaskConfig(
        goal=GoalConfig(terminate_on_success=True, success_bonus=100.0),
        obstacles=ObstacleConfig(layouts=("piers",)),
    ),
}
MAX_EPISODE_STEPS = 600  # control periods (600 s at the default 1 s)


def task_config(
    env_id: str, config: ShipTaskConfig | dict[str, Any] | None = None, **fields: Any
) -> ShipTaskConfig:
    """The validated config of ``env_id``: its defaults, updated by ``config`` then by ``fields``.

    Nested parts merge field by field: ``obstacles={"range_m": 1500}`` keeps Docking's pier layouts.
    """
    if isinstance(config, ShipTaskConfig):
        config = config.model_dump()
    merged = merge_trees(merge_trees(DEFAULTS[env_id].model_dump(), config or {}), fields)
    return ShipTaskConfig.model_validate(merged)


def make_task(
    env_id: str, num_envs: int, config: ShipTaskConfig | dict[str, Any] | None = None, **fields: Any
) -> ShipTask:
    """Build the batched task behind ``env_id`` for ``num_envs`` ships."""
    return ShipTask(num_envs, task_config(env_id, config, **fields))


for _env_id in DEFAULTS:
    register_task(_env_id, partial(make_task, _env_id), max_episode_steps=MAX_EPISODE_STEPS)

__all__ = ["DEFAULTS", "ShipTask", "ShipTaskConfig", "make_task", "task_config"]
