"""Real .rrd recordings of MAV, ship, generic and learner logging, read back with rerun's RrdReader."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import rerun as rr
from rerun.chunk import RrdReader

from actors.rerun_log.config import RerunConfig
from distributed.rerun_learner import LearnerLogger
from tests.rerun.helpers import columns_by_entity, rollout, rows_by_entity

STEPS = 12


@pytest.fixture(autouse=True)
def strict() -> None:
    """Bad archetype arguments raise instead of warning."""
    rr.set_strict_mode(True)


def save_cfg(tmp_path: Path, **kw: object) -> RerunConfig:
    return RerunConfig(recording_id="run-1", rrd_dir=str(tmp_path), every_k_episodes=1, **kw)


def test_mav_actor_logs_the_3d_scene_and_series(tmp_path: Path) -> None:
    logger = rollout("tether/MAV-CylinderClimb-v0", "mav-sim-0", save_cfg(tmp_path, env_indices=(1,)), STEPS)
    assert logger.errors == 0
    rrd = tmp_path / "mav-sim-0.rrd"
    rows, cols = rows_by_entity(rrd), columns_by_entity(rrd)
    base = "/actors/mav-sim-0/env-1"
    assert not any("/env-0" in e for e in cols)  # env 0 is not selected
    for name in (
        "mav/body",
        "mav/string",
        "mav/trail",
        "mav/body/thrust",
        "series/ppm_us",
        "series/altitude_m",
    ):
        assert rows[f"{base}/{name}"] == STEPS, name
    assert "Transform3D:translation" in cols[f"{base}/mav/body"]
    assert "Arrows3D:vectors" in cols[f"{base}/mav/body/thrust"]
    assert "LineStrips3D:colors" in cols[f"{base}/mav/string"]
    for static in ("mav/room", "mav/anchor", "mav/domain", "mav/body/shape"):
        assert f"{base}/{static}" in cols and f"{base}/{static}" not in rows, static
    assert {"wall", "env_step", "weight_version"} <= cols[f"{base}/mav/body"]


def test_ship_actor_logs_the_2d_map_and_series(tmp_path: Path) -> None:
    rollout("tether/Ship-Docking-v0", "ship-sim-0", save_cfg(tmp_path), STEPS)
    rrd = tmp_path / "ship-sim-0.rrd"
    rows, cols = rows_by_entity(rrd), columns_by_entity(rrd)
    base = "/actors/ship-sim-0/env-0"
    for name in ("ship/hull", "ship/path", "ship/rays", "series/rudder_deg", "series/reward_terms"):
        assert rows[f"{base}/{name}"] == STEPS, name
    assert rows[f"{base}/ship/docks"] == 1 and rows[f"{base}/ship/target/radius"] == 1  # once per episode
    assert "LineStrips2D:labels" in cols[f"{base}/ship/rays"]
    assert "Points2D:positions" in cols[f"{base}/ship/target"]


def test_generic_env_logs_obs_action_reward(tmp_path: Path) -> None:
    rollout("Pendulum-v1", "pendulum-sim-0", save_cfg(tmp_path), STEPS)
    rows = rows_by_entity(tmp_path / "pendulum-sim-0.rrd")
    base = "/actors/pendulum-sim-0/env-0/series"
    assert rows[f"{base}/obs"] == rows[f"{base}/action"] == rows[f"{base}/reward"] == STEPS


def snapshot(updates: int) -> dict:
    task = {
        "replay_size": {"sim": 900, "real": 100},
        "sampled": {"sim": 300, "real": 100},
        "version": 7,
        "updates": updates,
        "policy_lag": {"mav-sim-0": 2, "rig": 5},
        "eval_return": -3.5,
        "critic_loss": 0.4,
        "mean_q": 1.5,
        "td_error": 0.2,
    }
    return {
        "env_steps": 10,
        "updates": updates,
        "env_steps_per_s": 50.0,
        "updates_per_s": 40.0,
        "tasks": {"mav": task},
    }


def test_learner_logs_health_and_the_blueprint(tmp_path: Path) -> None:
    from actors.rerun_log.blueprint import make_blueprint

    blueprint = make_blueprint({"mav-sim-0": "mav", "rig": "mav"}, (0,), ("mav",))
    logger = LearnerLogger(save_cfg(tmp_path), blueprint)
    for u in range(3):
        logger.log_snapshot(snapshot(u))
    empty = snapshot(3)  # a source never filled: no series; one that emptied: still logged
    empty["tasks"]["mav"]["replay_size"] |= {"demo": 0, "real": 0}
    empty["tasks"]["mav"]["sampled"] |= {"demo": 0}
    logger.log_snapshot(empty)
    logger.close()
    rrd = tmp_path / "driver.rrd"
    rows = rows_by_entity(rrd)
    for name in ("critic_loss", "mean_q", "td_error", "eval_return", "sample_share/sim", "policy_lag/rig",
                 "version"):  # fmt: skip
        assert rows[f"/learner/mav/{name}"] == 4, name
    assert rows["/learner/mav/replay_size/real"] == 4 and rows["/learner/updates_per_s"] == 4
    assert "/learner/mav/replay_size/demo" not in rows and "/learner/mav/sample_share/demo" not in rows
    assert len(RrdReader(rrd).blueprints()) == 1


CHILD = """
import sys
from actors.rerun_log.config import RerunConfig
from tests.rerun.helpers import rollout
rollout("Pendulum-v1", "child-sim-0", RerunConfig.model_validate_json(sys.argv[1]), 5)
"""


def test_two_processes_share_one_recording(tmp_path: Path) -> None:
    cfg = save_cfg(tmp_path)
    subprocess.run(
        [sys.executable, "-c", CHILD, cfg.model_dump_json()], check=True, cwd=Path.cwd(), timeout=60
    )
    logger = LearnerLogger(cfg, None)
    logger.log_snapshot(snapshot(1))
    logger.close()
    recordings = [RrdReader(tmp_path / f).recordings()[0] for f in ("child-sim-0.rrd", "driver.rrd")]
    assert {r.recording_id for r in recordings} == {"run-1"}
    assert {r.application_id for r in recordings} == {"tether"}
    assert rows_by_entity(tmp_path / "child-sim-0.rrd")["/actors/child-sim-0/env-0/series/reward"] == 5


def test_the_blueprint_gives_the_scene_the_room_and_groups_the_learner_on_tabs() -> None:
    from actors.rerun_log.blueprint import LEARNER_GROUPS, make_blueprint

    ship = make_blueprint({"ship-sim-0": "ship"}, (0,), ("ship",)).root_container
    scene, right = ship.contents
    assert ship.column_shares == [7, 3] and scene.contents[0].name == "ship map (east right, north up)"
    learner = right.contents[1]
    names = [v.name for v in learner.contents]
    assert names == [f"ship: {g}" for g in LEARNER_GROUPS] + ["throughput"]
    assert learner.contents[0].contents == [f"$origin/{p}" for p in LEARNER_GROUPS["losses"]]
    pendulum = make_blueprint({"p-sim-0": "generic"}, (0,), ("p", "q")).root_container
    assert type(pendulum).__name__ == "Vertical"  # no scene: no empty column beside the series
    assert len(pendulum.contents[1].contents) == 2 * len(LEARNER_GROUPS) + 1
