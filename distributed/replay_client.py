"""The learner's view of ``K`` replay shards: sample across all of them, route priority updates back."""

from __future__ import annotations

from typing import Any

import numpy as np
import ray
from numpy.typing import NDArray

from distributed.replay import decode_keys
from learner.batch import SampleBatch


def concat_samples(parts: list[SampleBatch]) -> SampleBatch:
    """Join sample batches field by field."""
    fields = SampleBatch.__dataclass_fields__
    return SampleBatch(**{f: np.concatenate([getattr(p, f) for p in parts]) for f in fields})


class ReplayClient:
    """Samples ``batch_size`` rows split over shards in proportion to their sizes (so rows are uniform)."""

    def __init__(self, shards: list[Any], timeout_s: float, seed: int = 0) -> None:
        self.shards, self.timeout_s = shards, timeout_s
        self.rng = np.random.default_rng(seed)
        self.sizes: dict[str, list[int]] = {}
        self.inserted: dict[str, int] = {}

    def refresh(self) -> None:
        """Ask every shard for its table sizes and insert counts (one round trip, with a deadline)."""
        answers = ray.get([s.counts.remote() for s in self.shards], timeout=self.timeout_s)
        self.sizes = {t: [a[t][0] for a in answers] for t in answers[0]}
        self.inserted = {t: sum(a[t][1] for a in answers) for t in answers[0]}

    def request(self, task: str, batch_size: int) -> list[Any]:
        """Send sample calls (non-blocking); returns the refs to pass to :meth:`collect`."""
        sizes = np.array(self.sizes.get(task) or [1] * len(self.shards), float)
        if sizes.sum() == 0:
            sizes[:] = 1.0
        counts = self.rng.multinomial(batch_size, sizes / sizes.sum())
        return [s.sample.remote(task, int(k)) for s, k in zip(self.shards, counts, strict=True) if k > 0]

    def collect(self, refs: list[Any]) -> SampleBatch | None:
        """Wait (with the deadline) for a :meth:`request`; ``None`` if any shard is not ready to sample."""
        parts = ray.get(refs, timeout=self.timeout_s)
        if any(p is None for p in parts):
            return None
        return concat_samples(parts)

    def update_priorities(self, task: str, keys: NDArray[np.int64], td_abs: NDArray[np.floating]) -> None:
        """Fire-and-forget priority updates, routed to the shard each key came from."""
        _, _, shard = decode_keys(keys)
        for k, s in enumerate(self.shards):
            mask = shard == k
            if mask.any():
                s.update_priorities.remote(task, keys[mask], td_abs[mask])

    def stats(self) -> list[dict[str, Any]]:
        """Per-shard statistics."""
        return ray.get([s.stats.remote() for s in self.shards], timeout=self.timeout_s)
