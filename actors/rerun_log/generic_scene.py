"""Fallback painter for any Box env: observation and action vectors as time series."""

from __future__ import annotations

import rerun as rr

from actors.rerun_log.painter import ScenePainter, StepView, name_series


class GenericPainter(ScenePainter):
    """``series/obs`` and ``series/action`` of env ``k`` (one series per component)."""

    def __init__(self, obs_dim: int, act_dim: int) -> None:
        self.obs_dim, self.act_dim = obs_dim, act_dim

    def setup(self, rec: rr.RecordingStream, path: str, k: int) -> None:
        """Name the components ``obs[i]`` / ``action[i]``."""
        name_series(rec, f"{path}/series/obs", [f"obs[{i}]" for i in range(self.obs_dim)])
        name_series(rec, f"{path}/series/action", [f"action[{i}]" for i in range(self.act_dim)])

    def step(self, rec: rr.RecordingStream, path: str, k: int, view: StepView) -> None:
        """Log this step's observation and action."""
        rec.log(f"{path}/series/obs", rr.Scalars(view.obs[k]))
        rec.log(f"{path}/series/action", rr.Scalars(view.action[k]))
