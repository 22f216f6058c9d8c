"""What a scene painter is, what it is given each step, and the helpers every painter shares."""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import rerun as rr
from numpy.typing import NDArray

LINE = rr.Radius.ui_points(1.5)  # screen-space widths: readable at room and at harbour scale
THIN = rr.Radius.ui_points(0.75)


@dataclass(frozen=True)
class StepView:
    """One step of an actor's batch: the observation acted on, the env action, and what came back."""

    obs: NDArray[np.floating]
    action: NDArray[np.floating]
    reward: NDArray[np.floating]
    done: NDArray[np.bool_]
    info: dict[str, Any]


class ScenePainter:
    """Draws one env family. Subclasses override the hooks they need; every hook gets the env's path."""

    def setup(self, rec: rr.RecordingStream, path: str, k: int) -> None:
        """Static content of env ``k`` (logged once): fixed geometry, series names and colours."""

    def episode(self, rec: rr.RecordingStream, path: str, k: int) -> None:
        """Env ``k`` starts a logged episode: per-episode geometry, cleared trails."""

    def step(self, rec: rr.RecordingStream, path: str, k: int, view: StepView) -> None:
        """Env ``k``'s state after this step."""


def name_series(rec: rr.RecordingStream, path: str, names: Sequence[str]) -> None:
    """Give the series of the multi-scalar entity ``path`` their names (static, once)."""
    rec.log(path, rr.SeriesLines(names=list(names)), static=True)


def info_row(info: dict[str, Any], key: str, k: int) -> NDArray[np.float64] | None:
    """Row ``k`` of ``info[key]`` as floats, or ``None`` when the env does not report ``key``."""
    value = info.get(key)
    return None if value is None else np.asarray(value[k], dtype=np.float64)


class Trails:
    """The last ``points`` positions of each env's current episode."""

    def __init__(self, points: int) -> None:
        self.points = points
        self._trails: dict[int, deque[NDArray[np.float64]]] = {}

    def clear(self, k: int) -> None:
        """Start env ``k``'s trail afresh."""
        self._trails[k] = deque(maxlen=self.points)

    def add(self, k: int, position: NDArray[np.float64]) -> NDArray[np.float64]:
        """Append a position; returns the trail as an array ``(P, dim)``."""
        trail = self._trails.setdefault(k, deque(maxlen=self.points))
        trail.append(np.asarray(position, dtype=np.float64))
        return np.array(trail)


def tension_colour(tension_n: float, full_scale_n: float) -> list[int]:
    """Grey for a slack string, green to red as tension rises to ``full_scale_n``."""
    if tension_n <= 0.0:
        return [150, 150, 150]
    s = min(tension_n / full_scale_n, 1.0)
    return [int(255 * s), int(200 * (1.0 - s)), 40]
