"""The learner's view of ``K`` replay shards: sample across all of them, route priority updates back."""

from __future__ import annotations

from collections import deque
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
    """Samples ``batch_size`` rows split over shards in proportion to their sizes (so rows are uniform).

    The learner calls :meth:`next_batch`; each round trip brings ``prefetch`` batches and the next round
    trip is already in flight while the learner works through them, so the Ray call overhead is paid
    once per ``prefetch`` updates (with prioritized replay, priorities are at most that many updates old).
    """

    def __init__(self, shards: list[Any], timeout_s: float, seed: int = 0, prefetch: int = 4) -> None:
        self.shards, self.timeout_s, self.prefetch = shards, timeout_s, prefetch
        self.rng = np.random.default_rng(seed)
        self.sizes: dict[str, list[int]] = {}
        self.inserted: dict[str, int] = {}
        self._queues: dict[tuple[str, int], deque[SampleBatch]] = {}
        self._pending: dict[tuple[str, int], list[Any]] = {}

    def refresh(self) -> None:
        """Ask every shard for its table sizes and insert counts (one round trip, with a deadline)."""
        answers = ray.get([s.counts.remote() for s in self.shards], timeout=self.timeout_s)
        self.sizes = {t: [a[t][0] for a in answers] for t in answers[0]}
        self.inserted = {t: sum(a[t][1] for a in answers) for t in answers[0]}

    def next_batch(self, task: str, batch_size: int) -> SampleBatch | None:
        """The next batch of ``task``, or ``None`` while the replay's rate limiter holds sampling back.

        Raises Ray's errors (a shard restarting, a missed deadline); the request is then dropped.
        """
        key = (task, batch_size)
        queue = self._queues.setdefault(key, deque())
        if not queue:
            refs = self._pending.pop(key, None) or self._request(task, batch_size)
            queue.extend(self._collect(refs))
            self._pending[key] = self._request(task, batch_size)
        return queue.popleft() if queue else None

    def _request(self, task: str, batch_size: int) -> list[Any]:
        sizes = np.array(self.sizes.get(task) or [1] * len(self.shards), float)
        if sizes.sum() == 0:
            sizes[:] = 1.0
        counts = self.rng.multinomial(batch_size, sizes / sizes.sum())
        return [
            s.sample_many.remote(task, int(k), self.prefetch)
            for s, k in zip(self.shards, counts, strict=True)
            if k > 0
        ]

    def _collect(self, refs: list[Any]) -> list[SampleBatch]:
        parts: list[list[SampleBatch]] = ray.get(refs, timeout=self.timeout_s)
        ready = min(len(p) for p in parts)
        return [concat_samples([p[j] for p in parts]) for j in range(ready)]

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
