"""One replay shard: a :class:`Table` per task, persisted to an append-only :class:`SegmentLog`."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from distributed.persistence import SegmentLog
from distributed.replay import SourceDraw, Table, TableCounts
from distributed.replay_config import ReplayConfig
from learner.batch import SOURCES, SampleBatch, TransitionBatch

log = logging.getLogger(__name__)
KEY_WINDOW = 1024


class SeenKeys:
    """Idempotency keys ``actor_id:seq`` already stored, per actor: the highest seq and the last
    ``window`` seqs below it (a spool resends in order, so anything older than the window is a duplicate)."""

    def __init__(self, window: int = KEY_WINDOW) -> None:
        self.window = window
        self._high: dict[str, int] = {}
        self._recent: dict[str, set[int]] = {}

    @staticmethod
    def parse(key: str) -> tuple[str, int]:
        """``(actor_id, seq)`` of ``key``; raises ``ValueError`` if it is not ``actor_id:seq``."""
        actor, sep, seq = key.rpartition(":")
        if not sep or not actor or not seq.isdigit():
            raise ValueError(f"idempotency key must be 'actor_id:seq', got {key!r}")
        return actor, int(seq)

    def seen(self, key: str) -> bool:
        """Whether ``key`` was already added (or is older than the window)."""
        actor, seq = self.parse(key)
        high = self._high.get(actor)
        return high is not None and (seq <= high - self.window or seq in self._recent[actor])

    def add(self, key: str) -> None:
        """Remember ``key`` as stored."""
        actor, seq = self.parse(key)
        high = max(self._high.get(actor, seq), seq)
        self._high[actor] = high
        recent = self._recent.setdefault(actor, set())
        recent.add(seq)
        if len(recent) > 2 * self.window:  # amortised: prune once the set doubled
            recent.difference_update([s for s in recent if s <= high - self.window])


class ReplayShard:
    """The tables of every task of a run, in one process; restores itself from ``persist_dir``."""

    def __init__(
        self,
        specs: dict[str, tuple[int, ...]],
        cfg: ReplayConfig,
        *,
        shard: int = 0,
        persist_dir: str | Path | None = None,
        seed: int = 0,
    ) -> None:
        self.cfg, self.shard = cfg, shard
        self.rng = np.random.default_rng(seed + 1000 * shard)
        # spec: (obs_dim, act_dim) or (obs_dim, act_dim, reward_dim) for a multi-objective task
        self.tables = {task: Table(spec[0], spec[1], cfg, shard, *spec[2:]) for task, spec in specs.items()}
        self.restored_rows = 0
        self.unfit_records = 0  # intact records on disk that this run's tables could not hold
        self.keys, self.duplicates = SeenKeys(), 0
        self.log: SegmentLog | None = None
        if persist_dir is not None and cfg.persist:
            self.log = SegmentLog(
                Path(persist_dir), segment_rows=cfg.segment_rows, interval_s=cfg.persist_interval_s
            )
            for task, batch, key in self.log.replay():
                if task not in self.tables:
                    continue
                try:
                    self.restored_rows += self.tables[task].insert(batch)
                except ValueError as e:  # an intact record this table cannot hold (an obs-size change)
                    self.unfit_records += 1
                    log.warning("replay shard %d: a %s record does not fit its table (%s)", shard, task, e)
                    continue
                if key is not None:
                    self.keys.add(key)
            for (task, source), rows in self.log.pruned.items():  # rows ever inserted, not only those held
                if task in self.tables:
                    self.tables[task].stats.inserted[source] += rows
            for table in self.tables.values():
                table.settle_limiter()
            if self.restored_rows:
                log.info("replay shard %d restored %d rows from %s", shard, self.restored_rows, persist_dir)

    def _table(self, task: str) -> Table:
        try:
            return self.tables[task]
        except KeyError:
            raise ValueError(f"unknown task {task!r}; this replay holds {sorted(self.tables)}") from None

    def insert(self, task: str, batch: TransitionBatch, key: str | None = None) -> bool:
        """Store ``batch`` in ``task``'s table (validated first), append it to the on-disk log.

        A batch with an idempotency ``key`` (``actor_id:seq``) already stored is acknowledged and not stored
        again (counted in ``duplicates``); keys are persisted with the batch, so this survives a restart.
        Returns the back-pressure flag (:meth:`Table.inserts_ahead`); a new batch is stored either way.
        """
        table = self._table(task)
        if key is not None and self.keys.seen(key):
            self.duplicates += 1
            return table.inserts_ahead()
        table.insert(batch)
        if key is not None:
            self.keys.add(key)
        if self.log is not None:
            self.log.append(task, batch, key)
            self.log.prune({(t, s): self.cfg.capacity_of(s) for t in self.tables for s in SOURCES})
        return table.inserts_ahead()

    def inserts_ahead(self, task: str) -> bool:
        """Whether inserters of ``task`` should still wait for the learner."""
        return self._table(task).inserts_ahead()

    def sample(self, task: str, batch_size: int) -> SampleBatch | None:
        """A batch from ``task``'s table, or ``None`` while the rate limiter holds sampling back."""
        return self._table(task).sample(batch_size, self.rng)

    def update_priorities(self, task: str, keys: NDArray[np.int64], td_abs: NDArray[np.floating]) -> int:
        """Forward priority updates to ``task``'s table."""
        return self._table(task).update_priorities(keys, td_abs)

    def counts(self) -> dict[str, TableCounts]:
        """Each table's sizes, priority masses and rate-limiter counters (a restored shard counts every
        row its log was ever given, held or pruned): one cheap call for the learner's bookkeeping and its
        sampling plan over all shards."""
        return {task: t.counts() for task, t in self.tables.items()}

    def draw_many(self, task: str, plan: dict[str, SourceDraw], count: int) -> list[SampleBatch]:
        """``count`` draws of ``plan`` from ``task``'s table (the learner's client keeps the rate limit
        over all shards); fewer only if this shard holds none of the plan's sources."""
        table = self._table(task)
        if not any(source in table.rings for source in plan):
            return []
        return [table.draw(plan, self.rng) for _ in range(count)]

    def stats(self) -> dict[str, Any]:
        """Sizes, insert/sample counts per source and the newest policy version seen per actor."""
        return {
            task: {
                "size": t.sizes(),
                "inserted": dict(t.stats.inserted),
                "sampled": dict(t.stats.sampled),
                "actor_versions": dict(t.stats.actor_versions),
                "corrupt_records": self.log.corrupt_records if self.log else 0,
                "unfit_records": self.unfit_records,
                "duplicates": self.duplicates,
            }
            for task, t in self.tables.items()
        }

    def sync(self) -> None:
        """fsync the on-disk log now (called at checkpoints and at exit)."""
        if self.log is not None:
            self.log.sync()

    def nbytes(self) -> int:
        """Bytes held by the rings (for the memory benchmark)."""
        return sum(r.nbytes() for t in self.tables.values() for r in t.rings.values())
