"""Versioned weight broadcast: the learner ``ray.put``s once; actors fetch the newest by reference."""

from __future__ import annotations

from typing import Any

import ray

from learner.batch import PolicyWeights


class WeightStore:
    """Holds, per task, the newest ``(version, ObjectRef[PolicyWeights])``. Versions only go up."""

    def __init__(self) -> None:
        self._latest: dict[str, tuple[int, Any]] = {}

    def publish(self, task: str, version: int, ref_box: list[Any]) -> None:
        """Record a new version; ``ref_box`` is ``[ObjectRef]`` so Ray passes the reference, not the value."""
        current = self._latest.get(task, (0, None))[0]
        if version <= current:
            raise ValueError(f"task {task!r}: version {version} is not newer than {current}")
        self._latest[task] = (version, ref_box[0])

    def get_if_newer(self, task: str, version: int) -> list[Any] | None:
        """``[version, [ObjectRef]]`` if a newer version than ``version`` exists, else ``None``."""
        latest = self._latest.get(task)
        if latest is None or latest[0] <= version:
            return None
        return [latest[0], [latest[1]]]

    def versions(self) -> dict[str, int]:
        """Newest version per task."""
        return {task: v for task, (v, _) in self._latest.items()}


def publish(store: Any, task: str, weights: PolicyWeights, timeout_s: float) -> None:
    """Put ``weights`` in the object store once and announce it to ``store`` (a WeightStore actor)."""
    weights.check_finite()
    ref = ray.put(weights)
    ray.get(store.publish.remote(task, weights.version, [ref]), timeout=timeout_s)
