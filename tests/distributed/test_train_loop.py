"""The whole loop on a real local Ray: Pendulum learns with 2 sim actors, survives a killed actor and an
exception in env code, and ``resume`` continues the version lineage and the replay."""

from __future__ import annotations

import json
import threading
import time

import pytest

from deploy.config_loader import load_config
from distributed.run import Trainer

pytestmark = [pytest.mark.ray, pytest.mark.slow]
ENV = "tests.distributed.faulty_env:FaultyPendulum-v0"
RANDOM_PENDULUM_RETURN = -1200.0  # a uniform-random policy scores about -1200 +- 300


def _await(predicate, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


def test_pendulum_learns_survives_faults_and_resumes(ray_local, tmp_path):
    ray = ray_local
    overrides = [
        f"env.id={ENV}",
        "run.max_env_steps=12000",
        "run.eval_every_s=6",
        "run.progress_bar=false",
        "run.status_every_s=1",
        "run.checkpoint_every_s=5",
        "replay.persist_interval_s=0.5",
    ]
    trainer = Trainer(load_config("pendulum", overrides), tmp_path)
    result: dict = {}
    thread = threading.Thread(target=lambda: result.update(trainer.run()))
    thread.start()
    task = next(iter(trainer.tasks.values()))
    _await(lambda: trainer.updates > 500, 120, "learning to start")
    ray.kill(task.actors[0], no_restart=True)  # a dead actor process: the run must replace it
    thread.join(timeout=400)
    assert not thread.is_alive()

    assert result["env_steps"] >= 12000
    assert task.restarts >= 3  # 1 kill + each actor's injected env exception
    assert task.best_return > RANDOM_PENDULUM_RETURN + 600, task.best_return
    assert (tmp_path / "checkpoint" / "meta.json").is_file() and (tmp_path / "best" / "meta.json").is_file()
    lines = [json.loads(x) for x in (tmp_path / "metrics.jsonl").read_text().splitlines()]
    assert lines and all("env_steps_per_s" in x and "tasks" in x for x in lines)
    version, inserted = task.learner.version, result["env_steps"]

    resumed = Trainer(load_config("pendulum", [*overrides, "run.max_env_steps=14000"]), tmp_path, resume=True)
    rtask = next(iter(resumed.tasks.values()))
    assert rtask.learner.version == version  # the lineage continues from the checkpoint
    summary = resumed.run()
    assert rtask.learner.version > version
    assert summary["env_steps"] >= 14000
    meta = json.loads((tmp_path / "checkpoint" / "meta.json").read_text())
    assert meta["tasks"]["FaultyPendulum-v0"]["version"] == rtask.learner.version
    sizes = summary["tasks"]["FaultyPendulum-v0"]["replay_size"]
    assert sizes["sim"] >= inserted - 200  # the replay came back from disk (at most one interval lost)
