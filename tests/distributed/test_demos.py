"""Demonstrations into a run: a reference controller recorded in sim as demo transitions, checked against
the task before the run starts, stored in the replay's demo ring and sampled, and not stored twice on
resume."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from deploy.config_loader import load_config
from deploy.studies import record_demos
from deploy.studies.record_demos import record
from distributed.demos import read_demos
from distributed.env_spec import EnvSpec
from distributed.run import Trainer
from envs.mav.baselines import AttitudePD
from hardware_actor.demo import load_demos

SMALL = [
    "env.kwargs.max_episode_steps=20",
    "actors.num_actors=1",
    "actors.envs_per_actor=4",
    "actors.warmup_steps=0",
    "replay.min_size=200",
    "replay.source_fractions={sim: 0.5, demo: 0.5}",
    "run.eval_every_s=1000",
    "run.progress_bar=false",
]


def test_recorded_demos_are_checked_against_the_task(tmp_path) -> None:
    task = load_config("mav_string_climb_20hz", SMALL).all_tasks()[0]
    rows = record(task, AttitudePD(1.3), episodes=3, out=tmp_path / "d", seed=0)
    batches = list(load_demos(tmp_path / "d"))
    assert rows == sum(len(b) for b in batches) >= 3 * 18  # 3 episodes of up to 20 steps, 3-step windows
    assert {b.source for b in batches} == {"demo"} and {b.actor_id for b in batches} == {
        "demo-MAV-StringClimb-v0"
    }
    assert len(read_demos([str(tmp_path / "d")], EnvSpec(23, 4))) == len(batches)
    with pytest.raises(ValueError, match=r"demos: .*/d: obs has shape \(\d+, 23\), expected \(\d+, 3\)"):
        read_demos([str(tmp_path / "d")], EnvSpec(3, 1))
    with pytest.raises(ValueError, match=r"demos: .*/none: no demonstrations"):
        read_demos([str(tmp_path / "none")], EnvSpec(23, 4))


def test_demos_are_not_env_steps() -> None:
    from distributed.replay_config import ReplayConfig
    from distributed.shard import ReplayShard
    from tests.distributed.helpers import held, make_batch

    shard = ReplayShard({"t": (3, 2)}, ReplayConfig(min_size=1))
    shard.insert("t", make_batch(30, source="demo", actor_id="demo-t"))
    shard.insert("t", make_batch(7, actor_id="sim-0"))
    assert held(shard) == {"t": (37, 7)}  # rows held, env transitions inserted


@pytest.mark.ray
@pytest.mark.slow
def test_a_run_stores_its_demos_once_and_samples_them(ray_local, tmp_path) -> None:
    task = load_config("mav_string_climb_20hz", SMALL).all_tasks()[0]
    rows = record(task, AttitudePD(1.3), episodes=4, out=tmp_path / "demos", seed=1)
    overrides = [*SMALL, f"demos=[{tmp_path / 'demos'}]", "run.max_env_steps=1000", "run.status_every_s=0.2"]
    summary = Trainer(load_config("mav_string_climb_20hz", overrides), tmp_path / "run").run()
    stats = summary["tasks"]["MAV-StringClimb-v0"]
    assert stats["replay_size"]["demo"] == rows
    assert summary["env_steps"] >= 1000
    assert stats["sampled"]["demo"] > 0 and stats["sampled"]["sim"] > 0
    resumed = Trainer(
        load_config("mav_string_climb_20hz", [*overrides, "run.max_env_steps=1600"]),
        tmp_path / "run",
        resume=True,
    )
    again = resumed.run()["tasks"]["MAV-StringClimb-v0"]
    assert again["replay_size"]["demo"] == rows  # the replay came back with them; not stored twice
    assert again["replay_size"]["sim"] > stats["replay_size"]["sim"]


def test_record_demos_refuses_a_ship_config(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    monkeypatch.setattr(sys, "argv", ["record_demos", "--config", "ship_docking", "--out", str(tmp_path)])
    with pytest.raises(SystemExit):
        record_demos.main()
    assert "Ship-Docking-v0" in capsys.readouterr().err and not any(tmp_path.iterdir())
