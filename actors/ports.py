"""The ports of an acting loop: where its transitions go and where newer weights come from.

They live in ``actors/`` because their users sit on this floor or above it: the sim actor
(``distributed/sim_actor.py``) and any acting loop in ``hardware_actor/`` may name them without importing
upwards, and their implementations (the Ray adapters and the in-process ones in ``distributed/``) import
them downwards. Only ``learner.batch`` types cross them, so nothing here knows about Ray.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from learner.batch import PolicyWeights, TransitionBatch


@runtime_checkable
class TransitionSink(Protocol):
    """Takes an actor's transition batches, each with an idempotency key: a batch handed over twice with
    one key (a resend after a lost answer) is stored once.

    Calling loop::

        sink.resume()
        while not stopping:
            for batch in loop.step():
                seq += 1
                sink.insert(batch, key=f"{actor_id}:{epoch}:{seq}")
        # elsewhere, on stop: sink.interrupt()
    """

    def insert(self, batch: TransitionBatch, *, key: str) -> None:
        """Hand ``batch`` over; may wait a bounded time (earlier inserts pending, the learner behind).
        Raises if the receiver refused the batch (bad data); a lost answer is the sink's to resend."""

    def interrupt(self) -> None:
        """End any wait in :meth:`insert` now, and skip waits until :meth:`resume` (thread-safe)."""

    def resume(self) -> None:
        """Wait again when :meth:`insert` has to (the actor runs again)."""


@runtime_checkable
class WeightSource(Protocol):
    """Newer policy weights for an actor, asked without blocking its loop.

    Calling loop::

        while acting:
            step()
            weights = source.poll(policy.version)
            if weights is not None:
                policy.load(weights)
    """

    def poll(self, version: int) -> PolicyWeights | None:
        """Weights newer than ``version`` if they have arrived, else ``None`` at once (a request may then
        go out in the background). A source that is restarting costs this poll only: it never raises."""
