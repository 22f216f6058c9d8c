"""A Ray actor passed to another actor's constructor by its name, not by its handle.

Ray counts an actor handle in constructor arguments as an object-store reference, and for every actor
with ``max_restarts`` > 0 built with one it logs ``core_worker.cc: ... has constructor arguments in the
object store and max_restarts > 0`` (ray-project/ray#53727, #57838). A name is a plain string: the
constructing process looks the actor up itself, once, when it first calls it.
"""

from __future__ import annotations

from functools import cache
from typing import Any

import ray


@cache
def _handle(name: str, namespace: str) -> Any:
    return ray.get_actor(name, namespace=namespace)


class NamedActor:
    """Stands in for the handle of the named actor ``name``: ``named.method.remote(...)`` calls it."""

    def __init__(self, name: str, namespace: str) -> None:
        self.name, self.namespace = name, namespace

    def __reduce__(self) -> tuple[type[NamedActor], tuple[str, str]]:
        return NamedActor, (self.name, self.namespace)

    def __getattr__(self, method: str) -> Any:
        if method.startswith("_"):  # pickle's and copy's probes of an instance not yet initialised
            raise AttributeError(method)
        return getattr(_handle(self.name, self.namespace), method)
