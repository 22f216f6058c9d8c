"""The whole loop on a real local Ray: Pendulum learns with 2 sim actors, survives a killed actor and an
exception in env code, and ``resume`` continues the version lineage and the replay."""

from __future__ import annotations

import json
import shutil
import threading
import time

import pytest
import torch

from deploy.config_loader import load_config
from deploy.evaluate_checkpoint import evaluate_checkpoint
from distributed.checkpoints import load_run_checkpoint
from distributed.evaluation import EVAL_SEED_OFFSET
from distributed.run import Trainer

pytestmark = [pytest.mark.ray, pytest.mark.slow]
ENV = "tests.distributed.faulty_env:FaultyPendulum-v0"
# The best noise-free return on this run's evaluation episodes (seed run.seed + EVAL_SEED_OFFSET, 5 episodes)
# of 30 untrained actors (torch seeds 0..29: -1196 at best, -1422 on average) or of any constant torque
# (-1253 at best, zero torque): what a run that learned nothing could score on the same fixed evaluation.
UNLEARNED_RETURN = -1195.5
# For the tests that count env steps and updates, not learning: with the pendulum config's 256x256
# networks those runs wait on the learner (one update per env step) or share the 2 cores with its updates;
# the network size changes nothing they check
SMALL_NETS = ["agent.actor_hidden=[32]", "agent.critic_hidden=[32, 32]"]


def _await(predicate, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


@pytest.mark.timeout(900)  # 2.5 minutes at load 10 on the 2-core machine
def test_pendulum_learns_survives_faults_and_resumes(ray_local, tmp_path):
    ray = ray_local
    overrides = [
        f"env.id={ENV}",
        "run.max_env_steps=6000",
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

    assert result["env_steps"] >= 6000
    assert task.restarts >= 3  # 1 kill + each actor's injected env exception
    cfg = trainer.cfg.run
    final, _ = evaluate_checkpoint(
        tmp_path / "checkpoint", episodes=cfg.eval_episodes, seed=cfg.seed + EVAL_SEED_OFFSET
    )  # the run's last weights, flown noise-free on its evaluation episodes: no pick of the best
    assert final.mean_return > UNLEARNED_RETURN + 600, final.mean_return  # -141 in a run here
    assert task.best_return > UNLEARNED_RETURN + 800, task.best_return  # -145 in that run
    assert (tmp_path / "checkpoint" / "meta.json").is_file() and (tmp_path / "best" / "meta.json").is_file()
    lines = [json.loads(x) for x in (tmp_path / "metrics.jsonl").read_text().splitlines()]
    assert lines and all("env_steps_per_s" in x and "tasks" in x for x in lines)
    version, inserted = task.learner.version, result["env_steps"]
    # best/ holds the weights its evaluation flew, not the learner as it was when the result came back
    scored, _ = evaluate_checkpoint(
        tmp_path / "best", episodes=cfg.eval_episodes, seed=cfg.seed + EVAL_SEED_OFFSET
    )
    assert scored.mean_return == pytest.approx(task.best_return, rel=1e-9, abs=1e-9)

    other = Trainer(load_config("pendulum", [*overrides, "run.best_by=survival"]), tmp_path, resume=True)
    assert next(iter(other.tasks.values())).best_key == (float("-inf"),)  # another metric: a new search
    resumed = Trainer(load_config("pendulum", [*overrides, "run.max_env_steps=7000"]), tmp_path, resume=True)
    rtask = next(iter(resumed.tasks.values()))
    assert rtask.learner.version == version  # the lineage continues from the checkpoint
    assert rtask.best_key == task.best_key == (task.best_return,)  # and so does best/'s search
    summary = resumed.run()
    assert rtask.learner.version > version
    assert summary["env_steps"] >= 7000
    meta = json.loads((tmp_path / "checkpoint" / "meta.json").read_text())
    assert meta["tasks"]["FaultyPendulum-v0"]["version"] == rtask.learner.version
    sizes = summary["tasks"]["FaultyPendulum-v0"]["replay_size"]
    assert sizes["sim"] >= inserted - 200  # the replay came back from disk (at most one interval lost)

    # --init-from: a new run (another task name) starts from those networks, with nothing else carried over
    fresh = Trainer(load_config("pendulum", overrides), tmp_path / "fine", init_from=tmp_path / "checkpoint")
    ftask = next(iter(fresh.tasks.values()))
    saved = torch.load(tmp_path / "checkpoint" / "FaultyPendulum-v0.pt", weights_only=False)["actor"]
    for key, value in ftask.learner.actor.state_dict().items():
        assert torch.equal(value, saved[key]), key
    assert fresh.updates == 0 and fresh.elapsed_before == 0.0 and ftask.best_key == (float("-inf"),)
    assert ftask.learner.updates == 0  # else learner.updates_per_env_step would hold it until it caught up
    with pytest.raises(ValueError, match="do not fit task 'MAV-FreeFlight-v0'"):
        Trainer(load_config("mav_free_flight", []), tmp_path / "mav", init_from=tmp_path / "checkpoint")
    assert not (tmp_path / "mav").exists()  # refused before the run directory was made


def test_two_tasks_share_replay_and_learner_process(ray_local, tmp_path):
    cfg = load_config(
        "pendulum",
        [
            "run.max_seconds=300",  # a cap only: the test stops the run once both tasks have published
            "run.max_env_steps=null",  # (a total step count the faster task could reach alone)
            "run.progress_bar=false",
            "actors.num_actors=1",
            "replay.min_size=300",
            "run.eval_every_s=1000",
            "tasks=[{name: ship, env: {id: tether/Ship-PathPlanning-v0},"
            " agent: {actor_hidden: [32], critic_hidden: [32, 32]},"
            " actors: {num_actors: 1, envs_per_actor: 4, warmup_steps: 100}}]",
        ],
    )
    trainer = Trainer(cfg, tmp_path)
    result: dict = {}
    thread = threading.Thread(target=lambda: result.update(trainer.run()))
    thread.start()
    _await(lambda: all(t.learner.version > 1 for t in trainer.tasks.values()), 240, "both tasks to publish")
    trainer.stop()
    thread.join(timeout=120)
    assert not thread.is_alive() and trainer.stop_reason == "stop requested"  # not the cap
    tasks = result["tasks"]
    assert set(tasks) == {"Pendulum-v1", "ship"}
    for name, t in tasks.items():
        assert t["updates"] > 0 and t["version"] > 1, name  # each task has its own agent and versions
        assert sum(t["replay_size"].values()) > 0, name  # and its own table
    assert set(tasks["ship"]["policy_lag"]) == {"ship-sim-0"}


def test_learner_keeps_to_its_updates_per_env_step(ray_local, tmp_path):
    overrides = [
        "run.max_env_steps=3000",
        "run.progress_bar=false",
        "actors.num_actors=1",
        "replay.min_size=300",
        "replay.samples_per_insert=null",  # the learner's own cap is the only limit
        "learner.updates_per_env_step=0.05",
        "learner.publish_every=5",
        "run.eval_every_s=1000",
    ]
    summary = Trainer(load_config("pendulum", overrides), tmp_path).run()
    assert 0 < summary["updates"] <= 0.05 * summary["env_steps"] + 1  # uncapped: ~0.3 per env step


def test_update_cap_counts_from_the_resume_not_the_runs_past(ray_local, tmp_path):
    base = [
        "run.progress_bar=false",
        "actors.num_actors=1",
        "replay.min_size=300",
        "replay.samples_per_insert=null",
        *SMALL_NETS,
    ]
    first = Trainer(load_config("pendulum", [*base, "run.max_env_steps=2000"]), tmp_path).run()
    assert first["updates"] > 0.002 * 4000  # already above the cap that the resume sets
    capped = [*base, "run.max_env_steps=4000", "learner.updates_per_env_step=0.002"]
    second = Trainer(load_config("pendulum", capped), tmp_path, resume=True).run()
    new_updates, new_steps = second["updates"] - first["updates"], second["env_steps"] - first["env_steps"]
    assert 0 < new_updates <= 0.002 * new_steps + 1


def test_a_resumed_run_counts_the_env_steps_its_wrapped_replay_dropped(ray_local, tmp_path):
    small = ["run.progress_bar=false", "actors.num_actors=1", "replay.min_size=300", "run.eval_every_s=1000",
             "run.status_every_s=0.2", "replay.capacity=600", "replay.segment_rows=100",
             *SMALL_NETS]  # fmt: skip
    first = Trainer(load_config("pendulum", [*small, "run.max_env_steps=1200"]), tmp_path / "run").run()
    assert first["env_steps"] >= 1200
    shutil.copytree(tmp_path / "run", tmp_path / "older")  # a log written before shards kept pruned.json:
    (tmp_path / "older" / "replay" / "shard-0" / "pruned.json").unlink()  # the checkpoint's count fills in
    for run_dir in (tmp_path / "run", tmp_path / "older"):
        rows_before = len((run_dir / "metrics.jsonl").read_text().splitlines())
        again = load_config("pendulum", [*small, "run.max_env_steps=1500"])
        second = Trainer(again, run_dir, resume=True).run()
        resumed = (run_dir / "metrics.jsonl").read_text().splitlines()[rows_before:]
        steps = [json.loads(line)["env_steps"] for line in resumed]
        # the replay restored only ~600 rows: counted from those, the resumed run would start near 600
        assert steps and min(steps) >= first["env_steps"] and second["env_steps"] >= 1500, run_dir.name


def test_diverged_learner_stops_with_error_and_keeps_last_good_checkpoint(ray_local, tmp_path):
    import torch

    overrides = [
        "run.max_env_steps=100000",
        "run.progress_bar=false",
        "run.checkpoint_every_s=1",
        "replay.min_size=300",
        "run.eval_every_s=1000",
    ]
    trainer = Trainer(load_config("pendulum", overrides), tmp_path)
    errors: list[BaseException] = []

    def run():
        try:
            trainer.run()
        except FloatingPointError as e:
            errors.append(e)

    learner = next(iter(trainer.tasks.values())).learner
    diverge, update = threading.Event(), learner.update

    def diverging_update(batch, **kwargs):
        if diverge.is_set():  # in the learner's own thread, between two updates (never mid-backward)
            with torch.no_grad():
                next(learner.critics.parameters()).fill_(float("nan"))  # the critic diverges
        return update(batch, **kwargs)

    learner.update = diverging_update
    thread = threading.Thread(target=run)
    thread.start()
    _await(
        lambda: learner.updates > 50 and (tmp_path / "checkpoint" / "meta.json").is_file(),
        120,
        "a checkpoint",
    )
    diverge.set()
    thread.join(timeout=120)
    assert not thread.is_alive()
    assert len(errors) == 1
    assert "critic loss is nan" in str(errors[0])
    states, _ = load_run_checkpoint(tmp_path / "checkpoint")
    assert all(torch.isfinite(v).all() for v in states["Pendulum-v1"]["critics"].values())
    summary = json.loads((tmp_path / "summary.json").read_text())  # a run that raised still says how it ended
    assert summary["stop_reason"].startswith("learner diverged (") and summary["checkpoint"] is not None
