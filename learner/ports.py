"""What the learner loop samples from: one replay, wherever its shards live.

It lives in ``learner/`` with the :class:`learner.batch.SampleBatch` it hands out, so any floor may name
it; ``distributed.replay_client.ReplayClient`` implements it over Ray actors or in-process shards.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from learner.batch import SampleBatch


@runtime_checkable
class SampleSource(Protocol):
    """Batches per task, priority updates back, and the counts the learner paces itself by.

    Calling loop::

        source.refresh()                          # now and then: sizes and inserted counts
        batch = source.next_batch(task, 128)      # None while the rate limiter holds sampling back
        if batch is not None:
            result = learner.update(batch)
            source.update_priorities(task, batch.keys, result.td_abs)
        env_steps = sum(source.inserted.values())
    """

    inserted: dict[str, int]
    """Env transitions ever inserted, per task, as of the last :meth:`refresh`."""

    def refresh(self) -> None:
        """Read every table's counts again."""

    def next_batch(self, task: str, batch_size: int) -> SampleBatch | None:
        """The next batch of ``task``, or ``None`` while the rate limiter holds sampling back."""

    def update_priorities(self, task: str, keys: NDArray[np.int64], td_abs: NDArray[np.floating]) -> None:
        """New priorities for the rows ``keys`` came from (rows overwritten since are skipped)."""

    def stats(self) -> list[dict[str, Any]]:
        """Per-shard statistics: sizes, inserted and sampled counts, policy versions seen."""


@runtime_checkable
class PolicySteps(Protocol):
    """Where a split learner's actor steps run (PQL): the learner loop takes each critic step itself and
    hands the actor step it owes here, with that batch's observations.

    Calling loop::

        result = learner.update(batch, actor=False)
        if result.actor_due:
            actor_loss = steps.step(batch.obs)    # the loss of an earlier step, or None
        steps.sync()                              # before a checkpoint: the learner gets the actor's state
        steps.close()                             # at the end
    """

    def step(self, obs: NDArray[np.float32]) -> float | None:
        """Hand over one actor step on ``obs`` (it may be sent later, with others); the loss of the newest
        step that has finished, if any."""

    def sync(self) -> None:
        """Send the steps held back, wait for those in flight and load the actor and its optimiser into the
        learner."""

    def close(self) -> None:
        """Stop the actor steps' process."""
