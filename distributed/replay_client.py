"""The learner's view of ``K`` replay shards: one replay, whatever lives where.

Each batch is planned over all shards: its rows are split over the sources by ``replay.source_fractions``
(over the sources that hold data anywhere), then each source's rows over the shards that hold it, by their
share of its priority mass (prioritized replay) or of its rows. Every row's importance weight uses the
source's size and mass over all shards, and the batch's weights are normalised once, by their largest.
The rate limiter (``min_size``, ``samples_per_insert``) is kept here, over the sums of all shards, so a
shard is never asked for more than the whole replay allows and every drawn batch reaches the learner.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any

import numpy as np
from numpy.typing import NDArray

from distributed.replay import SourceDraw, TableCounts, decode_keys, normalise_weights, split_sources
from distributed.replay_config import ReplayConfig
from distributed.shard import ReplayShard
from distributed.shard_link import InlineLink, RayLink, ShardLink
from learner.batch import SampleBatch


def concat_samples(parts: list[SampleBatch]) -> SampleBatch:
    """Join sample batches field by field."""
    fields = SampleBatch.__dataclass_fields__
    return SampleBatch(**{f: np.concatenate([getattr(p, f) for p in parts]) for f in fields})


class ReplayClient:
    """Samples across ``shards`` (Ray actors of :class:`distributed.shard.ReplayShard`, or the shards
    themselves: :meth:`in_process`); a :class:`learner.ports.SampleSource`.

    The learner calls :meth:`next_batch`; each round trip brings up to ``prefetch`` batches and the next
    round trip is already in flight while the learner works through them, so the Ray call overhead is paid
    once per ``prefetch`` updates (with prioritized replay, priorities are at most that many updates old).
    """

    def __init__(
        self, shards: list[Any], cfg: ReplayConfig, timeout_s: float, seed: int = 0, prefetch: int = 4
    ) -> None:
        self.link: ShardLink = RayLink(shards, timeout_s)
        self.cfg, self.prefetch = cfg, prefetch
        self.rng = np.random.default_rng(seed)
        self.counts: dict[str, list[TableCounts]] = {}
        self.inserted: dict[str, int] = {}
        self._drawn: dict[str, int] = {}  # rows planned since the last refresh (the shards' counts lag)
        self._queues: dict[tuple[str, int], deque[SampleBatch]] = {}
        self._pending: dict[tuple[str, int], list[Any]] = {}

    @classmethod
    def in_process(
        cls, shards: list[ReplayShard], cfg: ReplayConfig, seed: int, prefetch: int
    ) -> ReplayClient:
        """A client of shards in this process (no Ray)."""
        client = cls([], cfg, 0.0, seed=seed, prefetch=prefetch)
        client.link = InlineLink(shards)
        return client

    @property
    def sizes(self) -> dict[str, list[int]]:
        """Rows held per task, per shard."""
        return {t: [c.size for c in cs] for t, cs in self.counts.items()}

    def refresh(self) -> None:
        """Ask every shard for its tables' counts (one round trip, with a deadline)."""
        answers = self.link.gather([self.link.call(k, "counts") for k in range(self.link.count)])
        self.counts = {t: [a[t] for a in answers] for t in answers[0]}
        self.inserted = {t: sum(c.env_inserted for c in cs) for t, cs in self.counts.items()}
        self._drawn = dict.fromkeys(self.counts, 0)

    def next_batch(self, task: str, batch_size: int) -> SampleBatch | None:
        """The next batch of ``task``, or ``None`` while the rate limiter holds sampling back.

        Raises Ray's errors (a shard restarting, a missed deadline); the request is then dropped.
        """
        key = (task, batch_size)
        queue = self._queues.setdefault(key, deque())
        if not queue:
            refs = self._pending.pop(key, None) or self._request(task, batch_size)
            queue.extend(self._collect(refs))
            self._pending[key] = self._request(task, batch_size)
        return queue.popleft() if queue else None

    def budget(self, task: str) -> float:
        """Rows the rate limiter lets the learner draw now, over all shards."""
        cs = self.counts.get(task, [])
        if sum(c.size for c in cs) < max(self.cfg.min_size, 1):
            return 0.0
        spi = self.cfg.samples_per_insert
        if spi is None:
            return math.inf
        inserted = sum(c.inserted - c.settled for c in cs)
        sampled = sum(c.sampled for c in cs) + self._drawn.get(task, 0)
        return spi * inserted + self.cfg.samples_per_insert_buffer - sampled

    def plan(self, task: str, batch_size: int) -> list[dict[str, SourceDraw]]:
        """Per shard, the rows of one batch to draw from each source (empty where a shard gives none)."""
        cs = self.counts[task]
        sizes = {s: sum(c.sizes.get(s, 0) for c in cs) for s in cs[0].sizes}
        mass = {s: sum(c.mass.get(s, 0.0) for c in cs) for s in sizes}
        plans: list[dict[str, SourceDraw]] = [{} for _ in cs]
        for source, rows in split_sources(sizes, self.cfg.source_fractions, batch_size, self.rng).items():
            share = np.array([c.mass.get(source, 0.0) for c in cs])
            for k, n in enumerate(self.rng.multinomial(rows, share / share.sum())):
                if n:
                    plans[k][source] = SourceDraw(int(n), sizes[source], mass[source])
        return plans

    def _request(self, task: str, batch_size: int) -> list[Any]:
        budget = self.budget(task) if task in self.counts else 0.0
        count = self.prefetch if math.isinf(budget) else min(self.prefetch, int(budget // batch_size))
        if count <= 0:
            return []
        self._drawn[task] += count * batch_size
        plans = self.plan(task, batch_size)
        return [self.link.call(k, "draw_many", task, p, count) for k, p in enumerate(plans) if p]

    def _collect(self, refs: list[Any]) -> list[SampleBatch]:
        if not refs:
            return []
        parts: list[list[SampleBatch]] = self.link.gather(refs)
        ready = min(len(p) for p in parts)
        return [normalise_weights(concat_samples([p[j] for p in parts])) for j in range(ready)]

    def update_priorities(self, task: str, keys: NDArray[np.int64], td_abs: NDArray[np.floating]) -> None:
        """Fire-and-forget priority updates, routed to the shard each key came from."""
        _, _, shard = decode_keys(keys)
        for k in range(self.link.count):
            mask = shard == k
            if mask.any():
                self.link.call(k, "update_priorities", task, keys[mask], td_abs[mask])

    def stats(self) -> list[dict[str, Any]]:
        """Per-shard statistics."""
        return self.link.gather([self.link.call(k, "stats") for k in range(self.link.count)])
