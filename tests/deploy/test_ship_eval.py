"""``tether eval --suite/--scenarios`` on a ship checkpoint: per-scenario results, JSON and PNGs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from distributed.checkpoints import save_run_checkpoint
from distributed.config import ExperimentConfig
from learner.ddpg import DDPGLearner

pytestmark = pytest.mark.slow  # flies whole suites of episodes: in make test, not the unit tier

ROOT = Path(__file__).resolve().parents[2]


def _ship_checkpoint(directory: Path) -> Path:
    cfg = ExperimentConfig.model_validate(
        {
            "env": {"id": "tether/Ship-PathPlanning-v0"},
            "agent": {"actor_hidden": [16], "critic_hidden": [16, 16]},
        }
    )
    learner = DDPGLearner(8, 1, cfg.agent)
    learner.publish()
    meta = {
        "config": cfg.model_dump(mode="json"),
        "tasks": {"Ship-PathPlanning-v0": {"env_id": cfg.env.id, "obs_dim": 8, "act_dim": 1, "version": 1}},
    }
    save_run_checkpoint(directory, {"Ship-PathPlanning-v0": learner.state_dict()}, meta)
    return directory


def _eval(*args: str) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "deploy.cli", "eval", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=ROOT)


def test_seed_suite_json_and_plots(tmp_path):
    import gymnasium as gym

    import envs  # noqa: F401

    obs_dim = gym.make("tether/Ship-PathPlanning-v0").observation_space.shape[0]
    assert obs_dim == 8
    ckpt = _ship_checkpoint(tmp_path / "ckpt")
    out = _eval("--checkpoint", str(ckpt), "--suite", "ship-seed", "--json", "--out", str(tmp_path / "plots"))
    assert out.returncode == 0, out.stderr[-3000:]
    results = json.loads(out.stdout.strip().splitlines()[-1])
    assert len(results) == 3
    keys = {
        "name",
        "success",
        "min_distance_m",
        "final_distance_m",
        "time_to_target_s",
        "contact",
        "survived",
        "episode_return",
    }
    for r in results:
        assert set(r) == keys
        assert 0 <= r["min_distance_m"] <= r["final_distance_m"] + 1e-6 or r["success"]
        assert (r["time_to_target_s"] is None) == (not r["success"])
    # the targets are 1.6-1.8 km away at the start: the closest approach can't be farther than that
    assert all(r["min_distance_m"] < 1600 * 1.15 for r in results)
    assert sorted(p.name for p in (tmp_path / "plots").glob("*.png")) == sorted(
        f"{r['name']}.png" for r in results
    )


def test_scenario_file_and_bad_field(tmp_path):
    ckpt = _ship_checkpoint(tmp_path / "ckpt")
    good = tmp_path / "s.yaml"
    good.write_text(
        "- name: close\n  start: {x: 0.0, y: 0.0, psi: 0.0, u: 7.0}\n  target: {x: 300.0, y: 0.0}\n"
        "  max_time_s: 120\n"
    )
    out = _eval("--checkpoint", str(ckpt), "--scenarios", str(good), "--json")
    assert out.returncode == 0, out.stderr[-3000:]
    (r,) = json.loads(out.stdout.strip().splitlines()[-1])
    assert r["name"] == "close" and r["min_distance_m"] < 300
    bad = tmp_path / "bad.yaml"
    bad.write_text("- name: x\n  start: {x: 0, y: 0, speed: 3}\n  target: {x: 1, y: 1}\n")
    out = _eval("--checkpoint", str(ckpt), "--scenarios", str(bad), "--json")
    assert out.returncode == 2 and "speed" in out.stderr


def test_a_scenario_longer_than_the_env_time_limit_is_flown_to_its_end():
    import torch

    from actors.policy import LocalPolicy
    from actors.scenario_eval import run_scenarios
    from envs.ship.scenarios import parse_scenarios

    policy = LocalPolicy(8, 1, (4,))
    with torch.no_grad():
        for p in policy.net.parameters():
            p.zero_()  # rudder 0: straight ahead
    (scenario,) = parse_scenarios(
        [
            {
                "name": "long",
                "start": {"x": 0, "y": 0, "psi": 0, "u": 7},
                "target": {"x": 300, "y": 0},
                "max_time_s": 650,
            }
        ]  # the env's own limit is 600 steps of 1 s
    )
    (result,), (path,) = run_scenarios("tether/Ship-PathPlanning-v0", {}, policy, [scenario])
    assert result.success and result.time_to_target_s is not None
    assert len(path) == 651  # one point per second, never reset half-way
    assert np.hypot(*(path[-1] - [300.0, 0.0])) == pytest.approx(result.final_distance_m, abs=10.0)


def test_obstacle_scenarios_pass_only_without_contact():
    from actors.scenario_eval import run_scenarios
    from envs.ship.baselines import HoldRudder
    from envs.ship.scenarios import Point, Scenario, Start

    start = Start(x=0.0, y=0.0, psi=0.0, u=7.0)  # heading north at 7 m/s: 2.1 km in 300 s
    wall_ahead = Scenario(
        name="wall-ahead", start=start, target=Point(x=3000.0, y=0.0),
        obstacles=[(1500.0, -1000.0, 1500.0, 1000.0)], max_time_s=300.0,
    )  # fmt: skip
    wall_beside = Scenario(
        name="wall-beside", start=start, target=Point(x=3000.0, y=0.0),
        obstacles=[(0.0, 400.0, 3000.0, 400.0)], max_time_s=300.0,
    )  # fmt: skip
    kwargs = {"ship": {"control_period_s": 5.0}}
    results, paths = run_scenarios(
        "tether/Ship-ObstacleAvoidance-v0", kwargs, HoldRudder(0.0), [wall_ahead, wall_beside]
    )
    ahead, beside = results
    assert ahead.contact and not ahead.survived and not ahead.success
    assert not beside.contact and beside.survived and beside.success
    assert ahead.min_distance_m is None and ahead.time_to_target_s is None  # no goal in this task
    assert paths[0][-1][0] < 1500.0 < paths[1][-1][0]  # stopped at the wall / went past it
