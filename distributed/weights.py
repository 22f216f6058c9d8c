"""Versioned weight broadcast: the learner ``ray.put``s once; actors fetch the newest by reference.

In one process (``tether train --local``) the same :class:`WeightStore` holds the weights themselves.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Generic, TypeVar

import ray

from learner.batch import PolicyWeights

Ref = TypeVar("Ref")
"""What the store holds per version: an ``ObjectRef[PolicyWeights]`` over Ray, the weights in one process."""


@dataclass(frozen=True)
class WeightsOffer(Generic[Ref]):
    """The newest version of a task's weights and where to get them (picklable: it crosses Ray)."""

    version: int
    ref: Ref


class WeightStore(Generic[Ref]):
    """Holds, per task, the newest version and its :data:`Ref`. Versions only go up."""

    def __init__(self) -> None:
        self._latest: dict[str, WeightsOffer[Ref]] = {}

    def publish(self, task: str, version: int, ref_box: list[Ref]) -> None:
        """Record a new version; ``ref_box`` is ``[ObjectRef]`` so Ray passes the reference, not the value."""
        current = self._latest[task].version if task in self._latest else 0
        if version <= current:
            raise ValueError(f"task {task!r}: version {version} is not newer than {current}")
        self._latest[task] = WeightsOffer(version, ref_box[0])

    def get_if_newer(self, task: str, version: int) -> WeightsOffer[Ref] | None:
        """The newest offer if it is newer than ``version``, else ``None`` (nothing to fetch)."""
        latest = self._latest.get(task)
        if latest is None or latest.version <= version:
            return None
        return latest

    def versions(self) -> dict[str, int]:
        """Newest version per task."""
        return {task: offer.version for task, offer in self._latest.items()}


def publish(store: Any, task: str, weights: PolicyWeights, timeout_s: float) -> None:
    """Put ``weights`` in the object store once and announce it to ``store`` (a WeightStore actor)."""
    weights.check_finite()
    ref = ray.put(weights)
    ray.get(store.publish.remote(task, weights.version, [ref]), timeout=timeout_s)


def publish_local(store: WeightStore[PolicyWeights], task: str, weights: PolicyWeights) -> None:
    """Announce ``weights`` to an in-process ``store``, checked as :func:`publish` checks them."""
    weights.check_finite()
    store.publish(task, weights.version, [weights])
