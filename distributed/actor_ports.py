"""The acting loop's ports (:mod:`actors.ports`) over Ray and in one process.

The Ray adapters cross to the actor process by their handles alone (``__reduce__``): what they have in
flight belongs to the process that sent it.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from typing import Any

import ray

from distributed.shard import ReplayShard
from distributed.weights import WeightsOffer, WeightStore
from learner.batch import PolicyWeights, TransitionBatch

INSERT_RETRY_S = 0.2


class RayShardSink:
    """Inserts into a replay shard actor with at most ``max_inflight`` pending; an insert the shard did not
    answer (it died and restarts, or timed out) is sent again with the same key, so the shard stores it
    exactly once and nothing is lost (counted in ``resent``). An insert the shard refused (bad data)
    raises from :meth:`insert`. While the shard says inserts are ahead of the learner, it waits."""

    def __init__(self, shard: Any, task: str, max_inflight: int) -> None:
        self.shard, self.task, self.max_inflight = shard, task, max_inflight
        self._stop = threading.Event()
        self._inflight: deque[tuple[Any, str, TransitionBatch]] = deque()
        self.resent = 0

    def __reduce__(self) -> tuple[type[RayShardSink], tuple[Any, str, int]]:
        return RayShardSink, (self.shard, self.task, self.max_inflight)

    def insert(self, batch: TransitionBatch, *, key: str) -> None:
        """Send ``batch`` once fewer than ``max_inflight`` inserts are pending (or :meth:`interrupt`)."""
        while len(self._inflight) >= self.max_inflight and not self._stop.is_set():
            self._settle_oldest()
        self._inflight.append((self.shard.insert.remote(self.task, batch, key=key), key, batch))

    def interrupt(self) -> None:
        """End the waits of :meth:`insert` (the actor is stopping)."""
        self._stop.set()

    def resume(self) -> None:
        """Wait for pending inserts and back-pressure again."""
        self._stop.clear()

    def _settle_oldest(self) -> None:
        """Wait for the oldest insert; send it again if the shard did not answer (dead, restarting or
        slow: the key makes a second copy a no-op); back off while inserts are ahead of the learner."""
        ref, key, batch = self._inflight.popleft()
        try:
            ahead = ray.get(ref, timeout=30.0)
        except ray.exceptions.RayTaskError:
            raise  # the shard ran the insert and refused it (bad data): surface it, do not hide it
        except (ray.exceptions.RayError, ray.exceptions.GetTimeoutError):
            self.resent += 1
            self._stop.wait(INSERT_RETRY_S)
            self._inflight.appendleft((self.shard.insert.remote(self.task, batch, key=key), key, batch))
            return
        if ahead:
            self._wait_for_learner()

    def _wait_for_learner(self, max_wait_s: float = 5.0) -> None:
        """Back-pressure: pause acting while replay says inserts are ahead of the learner's sampling."""
        deadline = time.monotonic() + max_wait_s
        delay = 0.002
        while not self._stop.is_set() and time.monotonic() < deadline:
            try:
                if not ray.get(self.shard.inserts_ahead.remote(self.task), timeout=max_wait_s):
                    return
            except ray.exceptions.RayError:
                return
            self._stop.wait(delay)
            delay = min(2 * delay, 0.05)


class RayWeightSource:
    """Polls a :class:`WeightStore` actor in two non-blocking steps (ask for an offer, then fetch its
    weights); a store that died or restarted (its answer, or the weights it pointed to, lost) costs that
    poll only and is counted in ``failures``: the next poll asks again."""

    def __init__(self, store: Any, task: str) -> None:
        self.store, self.task = store, task
        self.failures = 0
        self._request: Any = None  # ObjectRef[WeightsOffer | None]
        self._fetch: Any = None  # ObjectRef[PolicyWeights]

    def __reduce__(self) -> tuple[type[RayWeightSource], tuple[Any, str]]:
        return RayWeightSource, (self.store, self.task)

    def poll(self, version: int) -> PolicyWeights | None:
        """The weights fetched since the last poll, if any; else advance the request by one step."""
        try:
            if self._fetch is not None:
                ready, _ = ray.wait([self._fetch], timeout=0)
                if ready:
                    self._fetch = None
                    weights: PolicyWeights = ray.get(ready[0])
                    return weights
                return None
            if self._request is None:
                self._request = self.store.get_if_newer.remote(self.task, version)
                return None
            ready, _ = ray.wait([self._request], timeout=0)
            if ready:
                self._request = None
                offer: WeightsOffer[Any] | None = ray.get(ready[0])
                if offer is not None:
                    self._fetch = offer.ref
        except ray.exceptions.RayError:
            self._request = self._fetch = None
            self.failures += 1
        return None


class LocalShardSink:
    """Inserts into an in-process :class:`ReplayShard` at once (the caller paces acting and learning)."""

    def __init__(self, shard: ReplayShard, task: str) -> None:
        self.shard, self.task = shard, task

    def insert(self, batch: TransitionBatch, *, key: str) -> None:
        """Store ``batch`` now; a refused batch raises ``ValueError``."""
        self.shard.insert(self.task, batch, key=key)

    def interrupt(self) -> None:
        """Nothing waits in one process."""

    def resume(self) -> None:
        """Nothing waits in one process."""


class LocalWeightSource:
    """Reads an in-process :class:`WeightStore` that holds the weights themselves."""

    def __init__(self, store: WeightStore[PolicyWeights], task: str) -> None:
        self.store, self.task = store, task

    def poll(self, version: int) -> PolicyWeights | None:
        """The newest weights if newer than ``version``."""
        offer = self.store.get_if_newer(self.task, version)
        return None if offer is None else offer.ref
