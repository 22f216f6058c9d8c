"""The ship on a 2-D map: docks, target and reward radius, hull at its pose, path, range-sensor rays.

The map shows east to the right and north up (view ``(y_east, -x_north)``, metres). Pose, docks, target
and readings are read from the :class:`~envs.ship.tasks.ShipTask` (its public arrays); reward terms and
the distance from ``info``. After same-step autoreset an ended env's task state already belongs to the
next episode, so on that step only the ``info`` series are logged.
"""

from __future__ import annotations

import numpy as np
import rerun as rr
from numpy.typing import NDArray

from actors.rerun_log import draw
from actors.rerun_log.painter import LINE, THIN, ScenePainter, StepView, Trails, info_row, name_series
from envs.ship import container
from envs.ship.geometry import body_to_world, hull_outline
from envs.ship.state_layout import HEADING, POSITION, RUDDER, SHAFT
from envs.ship.tasks import ShipTask

Array = NDArray[np.float64]


def to_view(ne: Array) -> Array:
    """North-East points ``(..., 2)`` -> map view coordinates (east right, north up)."""
    ne = np.asarray(ne, dtype=np.float64)
    return np.stack([ne[..., 1], -ne[..., 0]], -1)


class ShipPainter(ScenePainter):
    """Paints one ship env under ``<path>/ship/...`` and its series under ``<path>/series/...``."""

    def __init__(self, task: ShipTask, trail_points: int = 300) -> None:
        self.task = task
        self.trails = Trails(trail_points)
        self.outline = hull_outline(container.L, container.B)
        obstacles = task.config.obstacles
        self.sensors = () if obstacles is None else obstacles.sensors
        self.sensor_body = np.array([[s.x_m, s.y_m] for s in self.sensors]).reshape(-1, 2)
        self.sensor_angle = np.radians([s.angle_deg for s in self.sensors])

    def setup(self, rec: rr.RecordingStream, path: str, k: int) -> None:
        """Series names: rudder command vs actual, reward terms."""
        name_series(rec, f"{path}/series/rudder_deg", ["command", "actual"])
        name_series(rec, f"{path}/series/reward_terms", list(self.task.objective_names))

    def episode(self, rec: rr.RecordingStream, path: str, k: int) -> None:
        """This episode's docks and target (with the reward and success radii); a fresh path."""
        task, goal = self.task, self.task.config.goal
        self.trails.clear(k)
        segments = task.segments[k][task.valid[k]].reshape(-1, 2, 2)
        rec.log(
            f"{path}/ship/docks", rr.LineStrips2D(list(to_view(segments)), radii=LINE, colors=[60, 60, 60])
        )
        if goal is None:
            return
        target = task.target[k]
        radius = (
            goal.boundary_radius_m
            if goal.reward == "boundary"
            else float(np.sqrt(np.mean(np.diag(np.array(goal.covariance_m2)))))
        )
        rings = [to_view(draw.circle(target, radius)), to_view(draw.circle(target, goal.success_radius_m))]
        rec.log(f"{path}/ship/target", rr.Points2D([to_view(target)], radii=THIN, colors=[0, 160, 0]))
        rec.log(
            f"{path}/ship/target/radius",
            rr.LineStrips2D(
                rings, radii=THIN, colors=[[0, 160, 0], [0, 90, 0]], labels=["reward", "success"]
            ),
        )

    def step(self, rec: rr.RecordingStream, path: str, k: int, view: StepView) -> None:
        """Hull, path and rays; rudder, shaft, distance, clearance and reward terms as series."""
        if not view.done[k]:
            self._scene(rec, path, k, view)
        terms = [info_row(view.info, f"reward_{name}", k) for name in self.task.objective_names]
        values = [float(t) for t in terms if t is not None]
        if len(values) == len(terms):
            rec.log(f"{path}/series/reward_terms", rr.Scalars(values))
        for key in ("distance_m", "clearance_m"):
            value = info_row(view.info, key, k)
            if value is not None and np.isfinite(value):
                rec.log(f"{path}/series/{key}", rr.Scalars(float(value)))

    def _scene(self, rec: rr.RecordingStream, path: str, k: int, view: StepView) -> None:
        x = self.task.x[k]
        pos, psi = x[None, POSITION], x[None, HEADING]
        hull = body_to_world(pos, psi, self.outline)[0]
        hull = np.vstack([hull, hull[:1]])
        rec.log(f"{path}/ship/hull", rr.LineStrips2D([to_view(hull)], radii=LINE, colors=[200, 40, 40]))
        rec.log(f"{path}/ship/path", rr.LineStrips2D([to_view(self.trails.add(k, x[POSITION]))], radii=THIN))
        if len(self.sensors):
            origin = body_to_world(pos, psi, self.sensor_body)[0]
            angle = psi[0] + self.sensor_angle
            reading = self.task.readings[k]
            ends = origin + reading[:, None] * np.stack([np.cos(angle), np.sin(angle)], -1)
            rec.log(
                f"{path}/ship/rays",
                rr.LineStrips2D(
                    list(to_view(np.stack([origin, ends], 1))),
                    radii=THIN,
                    colors=[255, 160, 0],
                    labels=[f"{s.name} {d:.0f} m" for s, d in zip(self.sensors, reading, strict=True)],
                ),
            )
        command_deg = float(np.degrees(view.action[k, 0] * container.DELTA_MAX))
        rec.log(f"{path}/series/rudder_deg", rr.Scalars([command_deg, float(np.degrees(x[RUDDER]))]))
        rec.log(f"{path}/series/shaft_rpm", rr.Scalars(float(x[SHAFT])))
