"""A fixed-capacity ring of transitions in preallocated numpy arrays."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FIELDS = ("obs", "action", "reward", "next_obs", "terminated", "discount", "policy_version", "actor_index")


class Ring:
    """Rows ``total - size .. total - 1`` of everything ever inserted; the oldest is overwritten first.

    A row is addressed by its insertion index ``i`` (stored at slot ``i % capacity``), so a priority
    update for a row that has since been overwritten can be recognised and ignored.
    """

    def __init__(self, capacity: int, obs_dim: int, act_dim: int, reward_dim: int = 0) -> None:
        self.capacity = capacity
        self.total = 0
        self.data: dict[str, NDArray[np.generic]] = {
            "obs": np.zeros((capacity, obs_dim), np.float32),
            "action": np.zeros((capacity, act_dim), np.float32),
            "reward": np.zeros((capacity, reward_dim) if reward_dim else capacity, np.float32),
            "next_obs": np.zeros((capacity, obs_dim), np.float32),
            "terminated": np.zeros(capacity, bool),
            "discount": np.zeros(capacity, np.float32),
            "policy_version": np.zeros(capacity, np.int64),
            "actor_index": np.zeros(capacity, np.int16),
        }

    @property
    def size(self) -> int:
        """Rows currently held."""
        return min(self.total, self.capacity)

    def nbytes(self) -> int:
        """Bytes held by the arrays."""
        return sum(a.nbytes for a in self.data.values())

    def insert(self, rows: dict[str, NDArray[np.generic]]) -> NDArray[np.int64]:
        """Append rows (keeping only the newest ``capacity``); return their insertion indices."""
        n = len(rows["reward"])
        idx = np.arange(self.total, self.total + n, dtype=np.int64)
        keep = idx[-self.capacity :]
        slots = keep % self.capacity
        for name in FIELDS:
            self.data[name][slots] = rows[name][-len(keep) :]
        self.total += n
        return keep

    def live(self, idx: NDArray[np.int64]) -> NDArray[np.bool_]:
        """Which insertion indices still hold their row."""
        return (idx >= self.total - self.size) & (idx < self.total)

    def gather(self, idx: NDArray[np.int64]) -> dict[str, NDArray[np.generic]]:
        """Rows at insertion indices ``idx`` (must be live)."""
        slots = idx % self.capacity
        return {name: arr[slots] for name, arr in self.data.items()}
