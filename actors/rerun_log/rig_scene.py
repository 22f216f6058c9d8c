"""The real MAV: the sim's MAV scene plus the rig's health (safety verdict, trips, loop overrun, mocap age).

``RigEnv`` reports, per step, ``info["safety"]`` (``None`` while the safety layer passes the command, else
the trip's reason), ``overrun_s`` (how late the fixed-rate clock's tick was) and ``mocap_age_s``.
"""

from __future__ import annotations

from typing import Any

import rerun as rr

from actors.rerun_log.config import RerunConfig
from actors.rerun_log.logger import RolloutLogger
from actors.rerun_log.mav_scene import MavPainter
from actors.rerun_log.offthread import OffThreadLogger
from actors.rerun_log.painter import StepView, info_row
from envs.mav.config import MavConfig
from envs.mav.goals import GoalConfig


class RigPainter(MavPainter):
    """:class:`MavPainter` (no thrust arrows) plus ``series/safety_ok``, ``series/safety_trips``,
    ``series/overrun_ms``, ``series/mocap_age_ms`` and a ``safety`` text log entry per trip."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.trips = 0

    def step(self, rec: rr.RecordingStream, path: str, k: int, view: StepView) -> None:
        """The MAV scene, then the safety verdict and the loop's timing."""
        super().step(rec, path, k, view)
        reason = view.info.get("safety", [None])[k]
        if reason is not None:
            self.trips += 1
            rec.log(f"{path}/safety", rr.TextLog(f"safety trip: {reason}", level=rr.TextLogLevel.WARN))
        rec.log(f"{path}/series/safety_ok", rr.Scalars(float(reason is None)))
        rec.log(f"{path}/series/safety_trips", rr.Scalars(float(self.trips)))
        for key in ("overrun_s", "mocap_age_s"):
            value = info_row(view.info, key, k)
            if value is not None:
                rec.log(f"{path}/series/{key[:-2]}_ms", rr.Scalars(1e3 * float(value)))


def rig_logger(cfg: RerunConfig, actor_id: str, mav: MavConfig, goal: GoalConfig) -> OffThreadLogger:
    """The hardware actor's logger for a ``RigEnv`` flying ``mav``/``goal``: every step of every episode,
    under ``actors/<actor_id>/env-0`` (``<actor_id>.rrd`` in mode ``save``), off the control thread."""
    painter = RigPainter(mav, goal, cfg.trail_points)
    return OffThreadLogger(RolloutLogger.open(cfg, actor_id, painter, 1, log_all=True))
