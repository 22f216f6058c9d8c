"""Is the MAV hanging still? Judged from a window of mocap *poses*, not from the differenced rates.

Velocities and angular rates differenced from noisy 100 Hz poses carry about 0.5 rad/s of noise on a
MAV that is perfectly still, so a threshold on them never fires; the poses themselves are steady to
millimetres. ``--auto-reset`` starts the next episode once the pose has stayed inside a small ball for
the whole window.
"""

from __future__ import annotations

from collections import deque

import numpy as np
from numpy.typing import NDArray

from envs.mav.layout import POS, QUAT


class StillnessDetector:
    """Feed it mocap states with their times; :meth:`still` once the last ``window_s`` barely moved."""

    def __init__(
        self, window_s: float = 1.0, max_offset_m: float = 0.02, max_angle_rad: float = 0.05
    ) -> None:
        self.window_s, self.max_offset_m, self.max_angle_rad = window_s, max_offset_m, max_angle_rad
        self._samples: deque[tuple[float, NDArray[np.float64], NDArray[np.float64]]] = deque()

    def reset(self) -> None:
        """Forget the window (after a stale or non-finite frame)."""
        self._samples.clear()

    def add(self, t: float, state: NDArray[np.floating]) -> None:
        """Record the 19-value mocap state seen at time ``t`` (s); a non-finite state restarts the window."""
        state = np.asarray(state, np.float64)
        if not np.all(np.isfinite(state)):
            self.reset()
            return
        self._samples.append((t, state[POS].copy(), state[QUAT].copy()))
        while self._samples and t - self._samples[0][0] > self.window_s:
            self._samples.popleft()

    def still(self) -> bool:
        """Whether the poses of a full window stayed within ``max_offset_m`` and ``max_angle_rad``."""
        if len(self._samples) < 2 or self._samples[-1][0] - self._samples[0][0] < 0.9 * self.window_s:
            return False
        pos = np.stack([p for _, p, _ in self._samples])
        quat = np.stack([q for _, _, q in self._samples])
        offset = np.linalg.norm(pos - pos.mean(0), axis=1).max()
        angle = 2.0 * np.arccos(np.clip(np.abs(quat @ quat[-1]), 0.0, 1.0)).max()
        return bool(offset <= self.max_offset_m and angle <= self.max_angle_rad)
