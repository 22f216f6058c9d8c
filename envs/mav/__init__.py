"""Tethered flapping-wing MAV: config, physics, mocap estimator, PPM cast, goals and Gymnasium envs.

Importing this package registers ``tether/MAV-StringClimb-v0``, ``tether/MAV-CylinderClimb-v0``,
``tether/MAV-FreeFlight-v0`` and ``tether/MAV-Waypoint-v0`` (single env and native vector entry point).
"""

from __future__ import annotations

from functools import partial

from envs.batched import register_task
from envs.mav.tasks import MavTask

ENV_IDS: dict[str, tuple[str, int]] = {
    "tether/MAV-StringClimb-v0": ("string_climb", 150),
    "tether/MAV-CylinderClimb-v0": ("cylinder_climb", 150),
    "tether/MAV-FreeFlight-v0": ("free_flight", 100),
    "tether/MAV-Waypoint-v0": ("waypoint", 150),
}  # goal, max episode steps (30 s / 20 s at 5 Hz)

for _env_id, (_goal, _steps) in ENV_IDS.items():
    register_task(_env_id, partial(MavTask, goal_name=_goal), max_episode_steps=_steps)

__all__ = ["ENV_IDS", "MavTask"]
