"""How a :class:`distributed.replay_client.ReplayClient` reaches its shards: Ray actors or plain objects.

A call is sent by the name of a :class:`distributed.shard.ReplayShard` method and resolved by
:meth:`ShardLink.gather`, so the client's planning and rate limiting are one code for both.
"""

from __future__ import annotations

from typing import Any, Protocol

import ray

from distributed.shard import ReplayShard


class ShardLink(Protocol):
    """Calls on ``K`` shards::

    pending = [link.call(k, "counts") for k in range(link.count)]
    answers = link.gather(pending)
    """

    count: int

    def call(self, shard: int, method: str, *args: Any) -> Any:
        """Start ``method(*args)`` on shard ``shard``; its answer comes from :meth:`gather`."""

    def gather(self, pending: list[Any]) -> list[Any]:
        """The answers of calls started with :meth:`call`, in order."""


class RayLink:
    """Shards as Ray actor handles; :meth:`gather` waits at most ``timeout_s`` (Ray's errors propagate)."""

    def __init__(self, handles: list[Any], timeout_s: float) -> None:
        self.handles, self.timeout_s, self.count = handles, timeout_s, len(handles)

    def call(self, shard: int, method: str, *args: Any) -> Any:
        """An ``ObjectRef`` of the call."""
        return getattr(self.handles[shard], method).remote(*args)

    def gather(self, pending: list[Any]) -> list[Any]:
        """``ray.get`` with the deadline."""
        return list(ray.get(pending, timeout=self.timeout_s))


class InlineLink:
    """Shards in this process: a call runs at once and its answer is its own handle."""

    def __init__(self, shards: list[ReplayShard]) -> None:
        self.shards, self.count = shards, len(shards)

    def call(self, shard: int, method: str, *args: Any) -> Any:
        """The call's answer."""
        return getattr(self.shards[shard], method)(*args)

    def gather(self, pending: list[Any]) -> list[Any]:
        """The answers as they are."""
        return list(pending)
