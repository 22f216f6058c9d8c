"""A vectorised sum tree for proportional prioritized replay (Schaul et al. 2016)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


class SumTree:
    """Leaf ``i`` holds priority ``p_i``; ``find`` maps uniform mass in ``[0, total)`` to leaves."""

    def __init__(self, capacity: int) -> None:
        self.size = 1
        while self.size < capacity:
            self.size *= 2
        self.nodes = np.zeros(2 * self.size)

    @property
    def total(self) -> float:
        """Sum of all priorities."""
        return float(self.nodes[1])

    def set(self, leaves: NDArray[np.int64], priorities: NDArray[np.floating]) -> None:
        """Set the priority of ``leaves`` (later duplicates win) and refresh their ancestors."""
        idx = np.asarray(leaves, np.int64) + self.size
        self.nodes[idx] = priorities
        idx = np.unique(idx // 2)
        while idx[0] >= 1:
            self.nodes[idx] = self.nodes[2 * idx] + self.nodes[2 * idx + 1]
            idx = np.unique(idx // 2)

    def get(self, leaves: NDArray[np.int64]) -> NDArray[np.float64]:
        """Priorities of ``leaves``."""
        return self.nodes[np.asarray(leaves, np.int64) + self.size]

    def find(self, mass: NDArray[np.floating]) -> NDArray[np.int64]:
        """Leaf index whose cumulative-priority interval contains each ``mass`` value."""
        mass = np.array(mass, np.float64)
        idx = np.ones(len(mass), np.int64)
        while idx[0] < self.size:
            left = 2 * idx
            go_right = mass >= self.nodes[left]
            mass = np.where(go_right, mass - self.nodes[left], mass)
            idx = np.where(go_right, left + 1, left)
        return idx - self.size
