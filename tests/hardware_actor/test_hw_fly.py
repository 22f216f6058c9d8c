"""``tether rig fly``: a checkpoint's policy flown noise-free on the emulator, with every transition kept."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from pydantic import ValidationError

from deploy.cli import main
from deploy.rig.fly import flight_plan
from distributed.checkpoints import save_run_checkpoint
from distributed.config import ExperimentConfig
from hardware_actor.rig_env import RigEnv
from hardware_actor.spool import TransitionSpool
from learner.ddpg import DDPGLearner

MAV_RUN: dict[str, Any] = {
    "env": {
        "id": "tether/MAV-StringClimb-v0",
        "kwargs": {"config": {"control_hz": 5.0}, "goal": {"height_weight": 2.0}, "max_episode_steps": 150},
    },
    "agent": {"actor_hidden": [16], "critic_hidden": [16, 16], "gamma": 0.9, "n_step": 2},
    "rig": {"emulate": True, "max_episode_steps": 40, "emulator_mav": {"airframe": {"k_bat": 0.84}}},
}


def _checkpoint(directory: Path, fields: dict[str, Any]) -> Path:
    cfg = ExperimentConfig.model_validate(fields)
    name = cfg.all_tasks()[0].task_name
    obs_dim, act_dim = (23, 4) if cfg.env.id.startswith("tether/MAV") else (8, 1)
    learner = DDPGLearner(obs_dim, act_dim, cfg.agent)
    learner.publish()
    info = {"env_id": cfg.env.id, "obs_dim": obs_dim, "act_dim": act_dim, "version": 1}
    meta = {"config": cfg.model_dump(mode="json"), "tasks": {name: info}}
    save_run_checkpoint(directory, {name: learner.state_dict()}, meta)
    return directory


def test_the_flight_plan_is_the_tasks_rate_goal_and_the_runs_emulated_mav() -> None:
    plan = flight_plan(ExperimentConfig.model_validate(MAV_RUN), "MAV-StringClimb-v0")
    assert plan.env_config.control_hz == 5.0 and plan.goal == {"height_weight": 2.0}
    assert plan.emulated_mav is not None and plan.emulated_mav.airframe.k_bat == 0.84
    assert (plan.max_episode_steps, plan.gamma, plan.n_step) == (40, 0.9, 2)  # the rig's episode length
    no_rig = flight_plan(ExperimentConfig.model_validate({**MAV_RUN, "rig": None}), "MAV-StringClimb-v0")
    assert no_rig.emulated_mav is None and no_rig.max_episode_steps == 150  # the emulator's own MAV
    stacked = {**MAV_RUN, "env": {**MAV_RUN["env"], "kwargs": {"frame_stack": 3}}}
    with pytest.raises(ValueError, match="frame_stack=3, but the rig observes one frame"):
        flight_plan(ExperimentConfig.model_validate(stacked), "MAV-StringClimb-v0")
    ship = ExperimentConfig.model_validate({"env": {"id": "tether/Ship-PathPlanning-v0"}})
    with pytest.raises(ValueError, match="Ship-PathPlanning-v0: only the MAV tasks"):
        flight_plan(ship, "Ship-PathPlanning-v0")


def test_the_rig_env_takes_the_tasks_goal_fields_and_names_a_bad_one(emulated) -> None:
    _, link, mocap = emulated
    env = RigEnv("tether/MAV-StringClimb-v0", link, mocap, goal={"height_weight": 2.0})
    assert env.goal.height_weight == 2.0
    with pytest.raises(ValidationError, match="height_wieght"):
        RigEnv("tether/MAV-StringClimb-v0", link, mocap, goal={"height_wieght": 2.0})


def test_fly_a_checkpoint_on_the_emulator_and_keep_every_transition(
    firmware_lib: Path, tmp_path: Path, capsys
) -> None:
    ckpt, out = _checkpoint(tmp_path / "ckpt", MAV_RUN), tmp_path / "flight"
    argv = ["rig", "fly", "--checkpoint", str(ckpt), "--out", str(out), "--emulate", "--episodes", "2"]
    argv += ["--max-steps", "4", "--firmware-lib", str(firmware_lib), "--stop-file", str(tmp_path / "STOP")]
    argv += ["--time-scale", "3"]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "flying MAV-StringClimb-v0 (tether/MAV-StringClimb-v0, 5 Hz)" in printed
    rows = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    assert [r["episode"] for r in rows] == [1, 2] and all(1 <= r["steps"] <= 4 for r in rows)
    assert rows[-1]["real_steps"] == sum(r["steps"] for r in rows)
    mean = re.search(r"flew 2 episodes, (\d+) real transitions: return (-?[\d.]+)", printed)
    assert mean and int(mean[1]) == rows[-1]["real_steps"]
    assert float(mean[2]) == pytest.approx(np.mean([r["reward"] for r in rows]), abs=0.006)
    spool = TransitionSpool(out, "fly")
    batches = [rec.batch for rec in spool.records()]
    spool.close()
    assert {b.source for b in batches} == {"real"} and sum(len(b) for b in batches) == rows[-1]["real_steps"]
    size = (out / "transitions.spool").stat().st_size
    with pytest.raises(SystemExit, match="already holds a flight"):
        main(argv)
    assert (out / "transitions.spool").stat().st_size == size and len(rows) == 2  # nothing overwritten


def test_fly_refuses_a_ship_checkpoint_and_a_bad_count_by_name(tmp_path: Path) -> None:
    ckpt = _checkpoint(
        tmp_path / "ship", {"env": {"id": "tether/Ship-PathPlanning-v0"}, "agent": MAV_RUN["agent"]}
    )
    argv = ["rig", "fly", "--checkpoint", str(ckpt), "--out", str(tmp_path / "f"), "--emulate"]
    (tmp_path / "f").mkdir()
    (tmp_path / "f" / "episodes.jsonl").touch()  # a flight stopped before its first episode: reusable
    with pytest.raises(SystemExit, match="only the MAV tasks"):
        main(argv)
    with pytest.raises(SystemExit, match="--episodes must be at least 1, got 0"):
        main([*argv, "--episodes", "0"])
    assert (tmp_path / "f" / "episodes.jsonl").read_text() == ""  # nothing written
