"""Replay shards and the weight store as real Ray actors."""

from __future__ import annotations

import numpy as np
import pytest

from distributed.replay_client import ReplayClient
from distributed.replay_config import ReplayConfig
from distributed.run import RemoteShard, RemoteWeightStore
from distributed.weights import publish
from learner.batch import PolicyWeights
from tests.distributed.helpers import make_batch

pytestmark = pytest.mark.ray
SPECS = {"mav": (3, 2)}


def test_killed_shard_restarts_with_its_data_and_its_count(ray_local, tmp_path):
    ray = ray_local
    cfg = ReplayConfig(min_size=1, persist_interval_s=0.1, capacity=40, segment_rows=20)  # it wraps
    shard = RemoteShard.options(num_cpus=0, max_restarts=-1).remote(SPECS, cfg, persist_dir=str(tmp_path))
    for k in range(5):
        ray.get(shard.insert.remote("mav", make_batch(20, start=20 * k)), timeout=30)
    pid = ray.get(shard.__ray_call__.remote(lambda self: __import__("os").getpid()), timeout=30)
    ray.kill(shard, no_restart=False)
    for _ in range(200):  # wait for the restarted process (kill is asynchronous)
        try:
            new_pid = ray.get(shard.__ray_call__.remote(lambda self: __import__("os").getpid()), timeout=10)
        except ray.exceptions.RayActorError:
            continue
        if new_pid != pid:
            break
    assert new_pid != pid
    # the newest 40 rows held, and all 100 counted (a run's env steps must not drop when a shard restarts)
    assert ray.get(shard.counts.remote(), timeout=30) == {"mav": (40, 100)}
    batch = ray.get(shard.sample.remote("mav", 64), timeout=30)
    assert batch is not None and set(batch.reward.astype(int)) <= set(range(60, 100))


def test_two_shards_are_sampled_together_and_priorities_routed(ray_local):
    ray = ray_local
    cfg = ReplayConfig(min_size=1, prioritized=True, persist=False)
    shards = [RemoteShard.options(num_cpus=0).remote(SPECS, cfg, shard=k) for k in range(2)]
    ray.get(shards[0].insert.remote("mav", make_batch(100, start=0)), timeout=30)
    ray.get(shards[1].insert.remote("mav", make_batch(300, start=1000)), timeout=30)
    client = ReplayClient(shards, timeout_s=30, seed=0, prefetch=3)
    client.refresh()
    assert client.sizes == {"mav": [100, 300]} and client.inserted == {"mav": 400}
    rewards = np.concatenate([client.next_batch("mav", 200).reward for _ in range(20)])
    assert np.mean(rewards >= 1000) == pytest.approx(0.75, abs=0.05)
    b = client.next_batch("mav", 50)
    assert len(b) == 50
    client.update_priorities("mav", b.keys, np.full(len(b), 5.0))
    prios = ray.get([s.__ray_call__.remote(lambda self: self.tables["mav"].max_priority) for s in shards])
    assert all(p > 1.0 for p in prios)


def test_weight_store_versions_only_go_up(ray_local):
    ray = ray_local
    store = RemoteWeightStore.remote()
    w = PolicyWeights(3, {"w": np.ones(2, np.float32)})
    publish(store, "mav", w, timeout_s=30)
    assert ray.get(store.get_if_newer.remote("mav", 3), timeout=30) is None
    version, (ref,) = ray.get(store.get_if_newer.remote("mav", 2), timeout=30)
    assert version == 3 and ray.get(ref).params["w"].tolist() == [1.0, 1.0]
    with pytest.raises(ValueError, match="not newer"):
        ray.get(store.publish.remote("mav", 3, [ray.put(w)]), timeout=30)
    with pytest.raises(FloatingPointError):
        publish(store, "mav", PolicyWeights(4, {"w": np.array([np.nan], np.float32)}), timeout_s=30)
    assert ray.get(store.versions.remote(), timeout=30) == {"mav": 3}
