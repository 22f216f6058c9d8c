"""Replay shards and the weight store as real Ray actors."""

from __future__ import annotations

import time

import numpy as np
import pytest

from distributed.replay import encode_keys
from distributed.replay_client import ReplayClient
from distributed.replay_config import ReplayConfig
from distributed.run import RemoteShard, RemoteWeightStore
from distributed.weights import WeightsOffer, publish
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
    counts = ray.get(shard.counts.remote(), timeout=30)["mav"]
    assert (counts.size, counts.env_inserted) == (40, 100)
    batch = ray.get(shard.sample.remote("mav", 64), timeout=30)
    assert batch is not None and set(batch.reward.astype(int)) <= set(range(60, 100))


def test_two_shards_are_sampled_together_and_priorities_routed(ray_local):
    ray = ray_local
    cfg = ReplayConfig(min_size=1, prioritized=True, persist=False)
    shards = [RemoteShard.options(num_cpus=0).remote(SPECS, cfg, shard=k) for k in range(2)]
    ray.get(shards[0].insert.remote("mav", make_batch(100, start=0)), timeout=30)
    ray.get(shards[1].insert.remote("mav", make_batch(300, start=1000)), timeout=30)
    client = ReplayClient(shards, cfg, timeout_s=30, seed=0, prefetch=3)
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
    offer = ray.get(store.get_if_newer.remote("mav", 2), timeout=30)
    assert isinstance(offer, WeightsOffer) and offer.version == 3
    assert ray.get(offer.ref).params["w"].tolist() == [1.0, 1.0]
    with pytest.raises(ValueError, match="not newer"):
        ray.get(store.publish.remote("mav", 3, [ray.put(w)]), timeout=30)
    with pytest.raises(FloatingPointError):
        publish(store, "mav", PolicyWeights(4, {"w": np.array([np.nan], np.float32)}), timeout_s=30)
    assert ray.get(store.versions.remote(), timeout=30) == {"mav": 3}


def _stored(shards: list, task: str = "mav") -> list:
    import ray

    return ray.get([s.counts.remote() for s in shards], timeout=30)


def test_with_two_shards_the_source_fractions_hold_though_real_rows_live_on_one(ray_local):
    """The rig inserts into shard 0 only; before, the learner split each batch by shard size, so the real
    share fell to about fraction / K (here 0.5 -> ~0.17 with 100 real rows among 600)."""
    ray = ray_local
    cfg = ReplayConfig(min_size=1, persist=False, source_fractions={"sim": 0.5, "real": 0.5})
    shards = [RemoteShard.options(num_cpus=0).remote(SPECS, cfg, shard=k) for k in range(2)]
    ray.get(shards[0].insert.remote("mav", make_batch(200, start=0)), timeout=30)
    ray.get(shards[0].insert.remote("mav", make_batch(100, start=5000, source="real", actor_id="rig")))
    ray.get(shards[1].insert.remote("mav", make_batch(300, start=1000)), timeout=30)
    client = ReplayClient(shards, cfg, timeout_s=30, seed=1, prefetch=4)
    client.refresh()
    batches = [client.next_batch("mav", 128) for _ in range(40)]
    real = np.concatenate([b.source_index == 1 for b in batches])  # SOURCES: sim, real, demo
    n = len(real)
    assert abs(real.mean() - 0.5) < 4 * np.sqrt(0.25 / n)  # within 4 standard errors of 0.5
    sim = np.concatenate([b.reward[b.source_index == 0] for b in batches])
    assert abs(np.mean(sim >= 1000) - 0.6) < 0.05  # sim rows uniform over both shards (300 of 500 on 1)
    assert all(len(b) == 128 for b in batches)


def test_with_two_shards_every_drawn_row_reaches_the_learner_and_the_rate_limit_is_global(ray_local):
    ray = ray_local
    cfg = ReplayConfig(min_size=1, persist=False, samples_per_insert=2.0, samples_per_insert_buffer=0)
    shards = [RemoteShard.options(num_cpus=0).remote(SPECS, cfg, shard=k) for k in range(2)]
    ray.get(shards[0].insert.remote("mav", make_batch(250, start=0)), timeout=30)
    ray.get(shards[1].insert.remote("mav", make_batch(50, start=1000)), timeout=30)
    client = ReplayClient(shards, cfg, timeout_s=30, seed=2, prefetch=3)
    delivered = 0
    for _ in range(30):
        client.refresh()
        while (b := client.next_batch("mav", 50)) is not None:
            delivered += len(b)
    drawn = sum(c["mav"].sampled for c in _stored(shards))
    assert delivered == drawn == 600  # 2 samples per insert of 300 rows: all of it, none lost in between


def test_with_two_shards_importance_weights_are_normalised_over_the_whole_replay(ray_local):
    """Prioritized: a row's weight is (N P(i)) ** -beta with N and the priority mass over both shards,
    divided by the batch's largest; computed here from the priorities set."""
    ray = ray_local
    beta = 0.5
    cfg = ReplayConfig(min_size=1, persist=False, prioritized=True, priority_alpha=1.0, priority_beta=beta,
                       priority_eps=1e-9)  # fmt: skip
    shards = [RemoteShard.options(num_cpus=0).remote(SPECS, cfg, shard=k) for k in range(2)]
    ray.get(shards[0].insert.remote("mav", make_batch(10, start=0)), timeout=30)
    ray.get(shards[1].insert.remote("mav", make_batch(30, start=100)), timeout=30)
    client = ReplayClient(shards, cfg, timeout_s=30, seed=3, prefetch=1)
    for k, n in ((0, 10), (1, 30)):  # shard 0's rows 4 x as likely as shard 1's
        keys = encode_keys(np.arange(n), 0, k)
        client.update_priorities("mav", keys, np.full(n, 4.0 if k == 0 else 1.0))
    client.refresh()  # after the (ordered) updates
    c = _stored(shards)
    assert c[0]["mav"].mass["sim"] == pytest.approx(40.0) and c[1]["mav"].mass["sim"] == pytest.approx(30.0)
    b = client.next_batch("mav", 2000)
    p = np.where(b.reward < 100, 4.0, 1.0) / 70.0  # P(i) over the whole replay
    expected = (40 * p) ** -beta
    np.testing.assert_allclose(b.weights, expected / expected.max(), rtol=1e-5)
    assert np.mean(b.reward < 100) == pytest.approx(40 / 70, abs=0.04)  # drawn by priority, over shards


def test_a_sim_actor_acts_on_while_its_weight_store_is_gone_and_takes_the_next_weights(ray_local):
    """Before, a poll of a dead or restarting store (or of the weights its answer pointed to) raised out of
    the acting loop, so the actor's loop failed and was restarted on every poll until the store was back."""
    from deploy.config_loader import load_config
    from distributed.actor_ports import RayShardSink, RayWeightSource
    from distributed.sim_actor import SimActor

    ray = ray_local
    task = load_config("pendulum", ["actors.envs_per_actor=2", "actors.weight_poll_s=0.0"]).all_tasks()[0]
    shard = RemoteShard.options(num_cpus=0).remote({task.task_name: (3, 1)}, ReplayConfig(persist=False))
    store = RemoteWeightStore.options(num_cpus=0).remote()
    weights = RayWeightSource(store, task.task_name)
    actor = SimActor(task, "sim-0", RayShardSink(shard, task.task_name, 4), weights, seed=0)
    params = {k: v.numpy().copy() for k, v in actor.loop.policy.net.state_dict().items()}
    publish(store, task.task_name, PolicyWeights(1, params), timeout_s=30)
    while actor.loop.policy.version < 1:  # two polls: the offer, then the weights
        actor.step()
    publish(store, task.task_name, PolicyWeights(2, params), timeout_s=30)
    weights._request = store.get_if_newer.remote(task.task_name, 1)
    ray.get(weights._request, timeout=30)  # answered (an offer of v2), not yet read by the actor
    ray.kill(store, no_restart=True)  # asynchronous: a call sent just after may still be answered
    deadline = time.monotonic() + 30
    while True:  # gone for good: from the first failed call on, every later poll fails
        try:
            ray.get(store.versions.remote(), timeout=30)
        except ray.exceptions.RayActorError:
            break
        assert time.monotonic() < deadline, "the killed weight store still answers"
    before, deadline = actor.loop.env_steps, time.monotonic() + 30
    while weights.failures == 0:  # polls answer as Ray delivers them: step until the failure is seen
        actor.step()  # must not raise: a failed poll costs that poll only
        assert time.monotonic() < deadline, "no poll of the killed store failed"
    for _ in range(20):
        actor.step()  # and the actor acts on after it
    assert actor.loop.env_steps > before + 20 and actor.loop.policy.version <= 2
    fresh = RemoteWeightStore.options(num_cpus=0).remote()  # the learner's next store (a restart)
    publish(fresh, task.task_name, PolicyWeights(3, params), timeout_s=30)
    weights.store = fresh
    deadline = time.monotonic() + 30
    while actor.loop.policy.version < 3:  # the fresh store's offer, then its weights
        actor.step()
        assert time.monotonic() < deadline, f"still on v{actor.loop.policy.version} 30 s after the new store"
    assert actor.loop.policy.version == 3 and weights.store is fresh
