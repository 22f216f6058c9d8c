"""A named actor crosses processes as its name alone and calls the actor it names."""

from __future__ import annotations

import copy
import pickle

import pytest

from distributed import named_actor
from distributed.named_actor import NamedActor


class _Shard:
    def insert(self, x: int) -> int:
        return x + 1


def test_a_named_actor_pickles_as_its_name_and_calls_the_actor_it_names(monkeypatch) -> None:
    looked_up: list[tuple[str, str]] = []

    def get_actor(name: str, namespace: str) -> _Shard:
        looked_up.append((name, namespace))
        return _Shard()

    monkeypatch.setattr(named_actor.ray, "get_actor", get_actor)
    named_actor._handle.cache_clear()
    data = pickle.dumps(NamedActor("tether-x-shard-0", "ns"))
    assert b"_Shard" not in data and len(data) < 200  # no handle in it: Ray inlines it, warns of nothing
    again = copy.deepcopy(pickle.loads(data))
    assert (again.name, again.namespace) == ("tether-x-shard-0", "ns")
    assert again.insert(1) == 2 and NamedActor("tether-x-shard-0", "ns").insert(2) == 3
    assert looked_up == [("tether-x-shard-0", "ns")]  # looked up once per process
    with pytest.raises(AttributeError):
        again._private  # noqa: B018
    named_actor._handle.cache_clear()
