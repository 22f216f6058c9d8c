"""Pick the scene painter for an env: the MAV 3D scene, the ship 2D map, or the generic series."""

from __future__ import annotations

from actors.rerun_log.generic_scene import GenericPainter
from actors.rerun_log.painter import ScenePainter
from envs.factory import BoxVectorEnv
from envs.frame_stack import base_task


def painter_for(env: BoxVectorEnv, trail_points: int = 300) -> ScenePainter:
    """The painter of ``env``'s family, read from its batched task; :class:`GenericPainter` otherwise."""
    from envs.mav.tasks import MavTask
    from envs.ship.tasks import ShipTask

    task = base_task(getattr(env.unwrapped, "task", None))
    if isinstance(task, MavTask):
        from actors.rerun_log.mav_scene import MavPainter

        return MavPainter.for_task(task, trail_points)
    if isinstance(task, ShipTask):
        from actors.rerun_log.ship_scene import ShipPainter

        return ShipPainter(task, trail_points)
    return GenericPainter(env.single_observation_space.shape[0], env.single_action_space.shape[0])
