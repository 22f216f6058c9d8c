"""The replay buffer: one table per task, one ring per source in a table, uniform or prioritized sampling.

This is a plain class; ``distributed/remote.py`` runs it as a Ray actor (one per shard). A Ray actor runs
one method at a time, so no locks are needed.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from distributed.replay_config import ReplayConfig
from distributed.ring import Ring
from distributed.sumtree import SumTree
from learner.batch import SOURCES, SampleBatch, TransitionBatch

MAX_SHARDS = 64


def encode_keys(idx: NDArray[np.int64], source: int, shard: int) -> NDArray[np.int64]:
    """Pack (insertion index, source, shard) into one int64 key per row."""
    return (idx * len(SOURCES) + source) * MAX_SHARDS + shard


def decode_keys(keys: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """Inverse of :func:`encode_keys`: ``(idx, source, shard)``."""
    keys = np.asarray(keys, np.int64)
    rest, shard = np.divmod(keys, MAX_SHARDS)
    idx, source = np.divmod(rest, len(SOURCES))
    return idx, source, shard


@dataclass(frozen=True)
class SourceDraw:
    """Rows to draw from one source ring, with that source's size and priority mass over every shard, so a
    row's importance weight is the same whichever shard holds it: ``(size * p / mass) ** -beta``."""

    rows: int
    size: int
    mass: float


@dataclass(frozen=True)
class TableCounts:
    """One table's numbers, for the learner's bookkeeping and its sampling plan over all shards."""

    size: int  # rows held
    env_inserted: int  # env transitions ever inserted (demos are not env steps), held or pruned
    inserted: int  # rows ever inserted, demos included (they fund samples like any row)
    settled: int  # rows the rate limiter counts as already sampled (restored from disk)
    sampled: int  # rows drawn
    sizes: dict[str, int]  # rows held per source
    mass: dict[str, float]  # priority mass per source (the ring's size without prioritized replay)


def split_sources(
    sizes: dict[str, int], fractions: dict[str, float], rows: int, rng: np.random.Generator
) -> dict[str, int]:
    """How many of ``rows`` come from each source: the configured ``fractions`` renormalised over the
    sources that hold data (by size where none of them has a fraction, or without fractions)."""
    present = [s for s in SOURCES if sizes.get(s, 0) > 0]
    if not present:
        return {}
    weights = np.array([fractions.get(s, 0.0) for s in present])
    if weights.sum() == 0:
        weights = np.array([sizes[s] for s in present])
    counts = rng.multinomial(rows, weights / weights.sum())
    return dict(zip(present, counts.tolist(), strict=True))


@dataclass
class TableStats:
    """Counters of one table, reported in the status line."""

    inserted: dict[str, int] = field(default_factory=lambda: dict.fromkeys(SOURCES, 0))
    sampled: dict[str, int] = field(default_factory=lambda: dict.fromkeys(SOURCES, 0))
    rejected: int = 0
    actor_versions: dict[str, int] = field(default_factory=dict)


class Table:
    """The transitions of one task: a :class:`Ring` (and optionally a :class:`SumTree`) per source."""

    def __init__(
        self, obs_dim: int, act_dim: int, cfg: ReplayConfig, shard: int = 0, reward_dim: int = 0
    ) -> None:
        self.obs_dim, self.act_dim, self.cfg, self.shard = obs_dim, act_dim, cfg, shard
        self.reward_dim = reward_dim  # 0: scalar reward; k: one reward per objective
        self.rings: dict[str, Ring] = {}  # created on first insert, so unused sources cost no memory
        self.trees: dict[str, SumTree] = {}
        self.max_priority = 1.0
        self.actor_ids: list[str] = []
        self.stats = TableStats()
        self.settled_inserts = 0  # rows the rate limiter counts as already sampled (see settle_limiter)

    @property
    def size(self) -> int:
        """Rows held over all sources."""
        return sum(r.size for r in self.rings.values())

    def sizes(self) -> dict[str, int]:
        """Rows held per source."""
        return {s: (self.rings[s].size if s in self.rings else 0) for s in SOURCES}

    def _ring(self, source: str) -> Ring:
        if source not in self.rings:
            self.rings[source] = Ring(
                self.cfg.capacity_of(source), self.obs_dim, self.act_dim, self.reward_dim
            )
            if self.cfg.prioritized:
                self.trees[source] = SumTree(self.cfg.capacity_of(source))
        return self.rings[source]

    def insert(self, batch: TransitionBatch) -> int:
        """Validate and append ``batch``; returns rows stored. Raises ``ValueError`` on bad data."""
        batch.validate(self.obs_dim, self.act_dim, self.reward_dim)
        if batch.actor_id not in self.actor_ids:
            self.actor_ids.append(batch.actor_id)
        rows = batch.arrays()
        rows["actor_index"] = np.full(len(batch), self.actor_ids.index(batch.actor_id), np.int16)
        ring = self._ring(batch.source)
        idx = ring.insert(rows)
        if self.cfg.prioritized:
            self.trees[batch.source].set(idx % ring.capacity, np.full(len(idx), self.max_priority))
        self.stats.inserted[batch.source] += len(batch)
        self.stats.actor_versions[batch.actor_id] = int(batch.policy_version.max())
        return len(batch)

    def inserts_ahead(self) -> bool:
        """True while inserts run ahead of the samples-per-insert ratio (sim inserters should wait).

        Nothing is ever dropped: this is back-pressure for the inserter, as Reverb's
        ``SampleToInsertRatio`` blocks inserts. Before ``min_size`` inserts are never held back.
        """
        spi = self.cfg.samples_per_insert
        if spi is None or self.size < self.cfg.min_size:
            return False
        inserted = sum(self.stats.inserted.values()) - max(self.cfg.min_size, self.settled_inserts)
        sampled = sum(self.stats.sampled.values())
        return spi * inserted - sampled > self.cfg.samples_per_insert_buffer

    def can_sample(self, batch_size: int) -> bool:
        """The rate limiter: enough data (``min_size``) and under the samples-per-insert cap."""
        if self.size < max(self.cfg.min_size, 1):
            return False
        spi = self.cfg.samples_per_insert
        if spi is None:
            return True
        inserted = sum(self.stats.inserted.values()) - self.settled_inserts
        sampled = sum(self.stats.sampled.values())
        return sampled + batch_size <= spi * inserted + self.cfg.samples_per_insert_buffer

    def settle_limiter(self) -> None:
        """Count every row stored so far as sampled at the configured ratio: rows restored from disk were
        trained on before the restart, so the learner waits for new inserts instead of running
        ``samples_per_insert`` x (everything restored) updates on old data first."""
        self.settled_inserts = sum(self.stats.inserted.values())
        self.stats.sampled = dict.fromkeys(SOURCES, 0)

    def counts(self) -> TableCounts:
        """Sizes, masses and the rate limiter's counters of this table."""
        sizes = self.sizes()
        mass = {s: (self.trees[s].total if self.cfg.prioritized else float(n)) for s, n in sizes.items() if n}
        inserted = self.stats.inserted
        return TableCounts(
            self.size, sum(n for s, n in inserted.items() if s != "demo"), sum(inserted.values()),
            self.settled_inserts, sum(self.stats.sampled.values()), sizes, mass,
        )  # fmt: skip

    def sample(self, batch_size: int, rng: np.random.Generator) -> SampleBatch | None:
        """Draw a batch from this table alone, or ``None`` if the rate limiter says not yet (importance
        weights normalised by the batch's largest)."""
        if not self.can_sample(batch_size):
            self.stats.rejected += 1
            return None
        c = self.counts()
        split = split_sources(c.sizes, self.cfg.source_fractions, batch_size, rng)
        batch = self.draw({s: SourceDraw(k, c.sizes[s], c.mass[s]) for s, k in split.items() if k}, rng)
        return normalise_weights(batch)

    def draw(self, plan: dict[str, SourceDraw], rng: np.random.Generator) -> SampleBatch:
        """Exactly ``plan[source].rows`` rows of each source (the caller keeps the rate limit), each with
        its unnormalised importance weight against the plan's global size and mass."""
        parts = [
            self._draw_source(source, d, rng) for source, d in plan.items() if d.rows and source in self.rings
        ]
        for source, d in plan.items():
            if source in self.rings:
                self.stats.sampled[source] += d.rows
        out = {name: np.concatenate([p[name] for p in parts]) for name in parts[0]}
        out.pop("actor_index")
        return SampleBatch(**out)

    def _draw_source(
        self, source: str, d: SourceDraw, rng: np.random.Generator
    ) -> dict[str, NDArray[np.generic]]:
        ring, s, k = self.rings[source], SOURCES.index(source), d.rows
        if self.cfg.prioritized:
            tree = self.trees[source]
            mass = (np.arange(k) + rng.random(k)) * (tree.total / k)  # stratified, as Schaul et al.
            slots = np.minimum(tree.find(np.minimum(mass, tree.total * (1 - 1e-12))), ring.capacity - 1)
            first = ring.total - ring.size
            idx = first + (slots - first % ring.capacity) % ring.capacity
            weights = (d.size * tree.get(slots) / d.mass) ** (-self.cfg.priority_beta)
        else:
            idx = ring.total - ring.size + rng.integers(0, ring.size, k)
            weights = np.ones(k)
        rows = ring.gather(idx)
        rows["weights"] = weights.astype(np.float32)
        rows["keys"] = encode_keys(idx, s, self.shard)
        rows["source_index"] = np.full(k, s, np.int8)
        return rows

    def update_priorities(self, keys: NDArray[np.int64], td_abs: NDArray[np.floating]) -> int:
        """Set ``p = (|td| + eps) ** alpha`` for rows still held; returns how many were updated."""
        if not self.cfg.prioritized:
            return 0
        idx, src, _ = decode_keys(keys)
        prio = (np.abs(np.asarray(td_abs, np.float64)) + self.cfg.priority_eps) ** self.cfg.priority_alpha
        updated = 0
        for s, source in enumerate(SOURCES):
            if source not in self.rings:
                continue
            ring = self.rings[source]
            mask = (src == s) & ring.live(idx)
            if mask.any():
                self.trees[source].set(idx[mask] % ring.capacity, prio[mask])
                updated += int(mask.sum())
        if updated:
            self.max_priority = max(self.max_priority, float(prio.max()))
        return updated


def normalise_weights(batch: SampleBatch) -> SampleBatch:
    """The batch with its importance weights divided by their largest (one normalisation per batch)."""
    return replace(batch, weights=(batch.weights / batch.weights.max()).astype(np.float32))
