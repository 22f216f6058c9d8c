"""``tether train --local``: the run's own learner, replay, chunker, acting loop and checkpoints in one
process, without Ray; and the typed ports both wirings implement."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

from actors.ports import TransitionSink, WeightSource
from deploy.cli import main
from deploy.config_loader import load_config
from deploy.evaluate_checkpoint import evaluate_checkpoint
from distributed.actor_ports import LocalShardSink, LocalWeightSource, RayShardSink, RayWeightSource
from distributed.evaluation import EVAL_SEED_OFFSET
from distributed.local_run import LocalTrainer
from distributed.replay_client import ReplayClient
from distributed.replay_config import ReplayConfig
from distributed.shard import ReplayShard
from distributed.weights import WeightsOffer, WeightStore, publish_local
from learner.batch import PolicyWeights
from learner.ports import PolicySteps, SampleSource
from tests.distributed.helpers import make_batch
from tests.distributed.test_train_loop import UNLEARNED_RETURN

SMALL = [
    "agent.actor_hidden=[64, 64]",
    "agent.critic_hidden=[128, 128]",
    "actors.weight_poll_s=0",  # weights every step: the run is the same run each time (no clock in it)
    "actors.num_actors=1",
    "replay.min_size=500",
    "run.eval_every_s=1000",
    "run.status_every_s=1",
]


@pytest.mark.slow
@pytest.mark.timeout(300)  # about 20 s of one core
def test_pendulum_learns_in_one_process_and_its_checkpoint_evaluates(tmp_path, capsys) -> None:
    run_dir = tmp_path / "run"
    args = ["train", "--local", "--config", "pendulum", "--run-dir", str(run_dir), "--max-env-steps", "3000"]
    assert main([*args, *[a for s in SMALL for a in ("--set", s)], "--set", "run.progress_bar=false"]) == 0
    assert "run finished: " in capsys.readouterr().out

    meta = json.loads((run_dir / "checkpoint" / "meta.json").read_text())
    assert meta["env_steps"] >= 3000 and meta["tasks"]["Pendulum-v1"]["version"] > 1
    lines = [json.loads(x) for x in (run_dir / "metrics.jsonl").read_text().splitlines()]
    assert lines and all("env_steps_per_s" in x and "tasks" in x for x in lines)
    assert any(run_dir.glob("replay/shard-0/segment-*"))  # the replay persisted as a Ray run's does
    cfg = load_config("pendulum", SMALL).run
    result, env_id = evaluate_checkpoint(
        run_dir / "checkpoint", episodes=cfg.eval_episodes, seed=cfg.seed + EVAL_SEED_OFFSET
    )
    assert env_id == "Pendulum-v1"
    assert result.mean_return > UNLEARNED_RETURN + 600, result.mean_return


def test_a_local_run_names_what_it_does_not_support(tmp_path) -> None:
    cfg = load_config(
        "pendulum",
        [
            "replay.samples_per_insert=null",
            "learner.updates_per_env_step=null",
            "eval_scenarios=x.yaml",
            "learner.split=true",
        ],
    )
    match = r"--local does not support: learner.split \(the policy learner is a Ray actor\); eval_.*; no rate"
    with pytest.raises(ValueError, match=match):
        LocalTrainer(cfg, tmp_path)
    assert not any(tmp_path.iterdir())  # refused before anything was written


def test_both_wirings_implement_the_ports() -> None:
    shard, store = ReplayShard({"mav": (3, 2)}, ReplayConfig(persist=False)), WeightStore[PolicyWeights]()
    sinks: list[TransitionSink] = [LocalShardSink(shard, "mav"), RayShardSink(None, "mav", 4)]
    sources: list[WeightSource] = [LocalWeightSource(store, "mav"), RayWeightSource(None, "mav")]
    assert all(isinstance(s, TransitionSink) for s in sinks)
    assert all(isinstance(s, WeightSource) for s in sources)
    sink = pickle.loads(pickle.dumps(sinks[1]))  # how it crosses to the actor process: handle, task, limit
    assert (sink.task, sink.max_inflight, len(sink._inflight)) == ("mav", 4, 0)
    client = ReplayClient.in_process([shard], ReplayConfig(persist=False), seed=0, prefetch=1)
    assert isinstance(client, SampleSource) and isinstance(
        ReplayClient([], ReplayConfig(), 1.0), SampleSource
    )


def test_the_weight_store_offers_a_frozen_dataclass_and_the_local_ports_move_data() -> None:
    store: WeightStore[PolicyWeights] = WeightStore()
    weights = PolicyWeights(3, {"w": np.ones(2, np.float32)})
    publish_local(store, "mav", weights)
    offer = store.get_if_newer("mav", 2)
    assert offer == WeightsOffer(3, weights) and store.get_if_newer("mav", 3) is None
    with pytest.raises(AttributeError):
        offer.version = 4  # type: ignore[misc]
    assert LocalWeightSource(store, "mav").poll(0) is weights
    with pytest.raises(FloatingPointError):
        publish_local(store, "mav", PolicyWeights(4, {"w": np.array([np.nan], np.float32)}))

    shard = ReplayShard({"mav": (3, 2)}, ReplayConfig(min_size=1, persist=False))
    sink = LocalShardSink(shard, "mav")
    sink.insert(make_batch(10), key="a:e:1")
    sink.insert(make_batch(10), key="a:e:1")  # a resend: stored once
    client = ReplayClient.in_process([shard], shard.cfg, seed=0, prefetch=2)
    client.refresh()
    assert client.inserted == {"mav": 10} and shard.duplicates == 1
    batch = client.next_batch("mav", 4)
    assert batch is not None and len(batch) == 4


class _DivergingPolicySteps:
    """A split learner's policy half (a :class:`PolicySteps`) whose actor turns NaN after the run's last
    sync: the final checkpoint's sync is where the run learns of it."""

    def __init__(self) -> None:
        self.owed = 0
        self.closed = False

    def step(self, obs: np.ndarray) -> float | None:
        self.owed += 1
        return None

    def sync(self) -> None:
        if self.owed:  # the first sync comes before any step (the run's first evaluation)
            raise FloatingPointError("policy half: actor loss is nan at update 7")

    def close(self) -> None:
        self.closed = True


def test_a_policy_half_diverged_at_the_last_sync_keeps_the_last_checkpoint_and_says_so(tmp_path) -> None:
    cfg = load_config("pendulum", [*SMALL, "run.max_env_steps=800", "run.checkpoint_every_s=1000"])
    trainer = LocalTrainer(cfg, tmp_path)
    steps = _DivergingPolicySteps()
    assert isinstance(steps, PolicySteps)
    (task,) = trainer.tasks.values()
    task.policy_steps = steps
    trainer.run()
    assert steps.owed == task.learner.updates > 0 and steps.closed  # every owed step went to the half
    assert not (tmp_path / "checkpoint").exists()  # no checkpoint of a diverged learner
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["stop_reason"] == (
        "learner diverged (policy half: actor loss is nan at update 7); the checkpoint holds the last "
        "finite state"
    )
