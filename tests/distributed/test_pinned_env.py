"""A checkpoint pins its env: the kwargs that rebuild it with every default resolved, so a later change of
a default does not silently change what a shipped policy flies."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from distributed.checkpoints import load_policy, save_run_checkpoint
from distributed.config import ExperimentConfig, TaskConfig
from distributed.env_spec import env_spec
from envs.batched import inner_task, pinned_kwargs
from envs.factory import make_vector_env
from learner.ddpg import DDPGLearner

ROOT = Path(__file__).resolve().parents[2]
MAV = "tether/MAV-StringClimb-v0"


def _dumps(env) -> list[dict]:
    task = inner_task(env)
    if hasattr(task, "cfg"):  # the MAV: its config, goal and observation view
        return [task.cfg.model_dump(), task.goal.model_dump(), {"raw": task.raw_observation}]
    return [task.config.model_dump()]


@pytest.mark.parametrize(
    ("env_id", "kwargs"),
    [
        (MAV, {"randomise": False, "frame_stack": 3, "frame_spacing": 2, "max_episode_steps": 40}),
        (MAV, {"observation": "raw", "config": {"control_hz": 5.0}, "goal": {"swing_m": 0.3}}),
        ("tether/Ship-ObstacleAvoidance-v0", {"obstacles": {"range_m": 900.0}, "max_episode_steps": 12}),
    ],
)
def test_the_pinned_kwargs_rebuild_the_same_env(env_id, kwargs) -> None:
    env = make_vector_env(env_id, 2, **kwargs)
    pinned = pinned_kwargs(env)
    assert pinned is not None and pinned["max_episode_steps"] == env.unwrapped.max_episode_steps
    again = make_vector_env(env_id, 2, **json.loads(json.dumps(pinned)))  # as a meta.json keeps it
    assert _dumps(again) == _dumps(env)
    assert again.single_observation_space == env.single_observation_space
    assert again.unwrapped.max_episode_steps == env.unwrapped.max_episode_steps
    assert _dumps(make_vector_env(env_id, 2)) != _dumps(env)  # the kwargs changed something to keep


def test_a_gymnasium_env_has_nothing_to_pin() -> None:
    assert pinned_kwargs(make_vector_env("Pendulum-v1", 1)) is None
    assert env_spec(TaskConfig(env={"id": "Pendulum-v1"})).pinned_kwargs is None


def test_a_run_checkpoint_pins_each_task_env(tmp_path) -> None:
    """``tether train`` writes the spec's pinned kwargs into the checkpoint (a short local run)."""
    from deploy.cli import main

    run_dir = tmp_path / "run"
    sets = ["agent.actor_hidden=[8]", "agent.critic_hidden=[8]", "actors.num_actors=1",
            "actors.envs_per_actor=2", "replay.min_size=50", "actors.warmup_steps=50",
            "run.progress_bar=false", "env.kwargs.max_episode_steps=20", "rerun.mode=off"]  # fmt: skip
    args = ["train", "--local", "--config", "mav_string_climb_5hz", "--run-dir", str(run_dir)]
    assert main([*args, "--max-env-steps", "120", *[a for s in sets for a in ("--set", s)]]) == 0
    meta = json.loads((run_dir / "checkpoint" / "meta.json").read_text())
    pinned = meta["tasks"]["MAV-StringClimb-v0"]["env_kwargs_pinned"]
    built = make_vector_env(MAV, 1, **meta["config"]["env"]["kwargs"])
    assert pinned == json.loads(json.dumps(pinned_kwargs(built)))
    assert pinned["max_episode_steps"] == 20 and pinned["config"]["control_hz"] == 5.0


SMALL = {"actor_hidden": [8], "critic_hidden": [8, 8]}


def _checkpoint(directory: Path, pinned: dict | None) -> Path:
    cfg = ExperimentConfig.model_validate({"env": {"id": MAV}, "agent": SMALL})
    learner = DDPGLearner(23, 4, cfg.agent)
    learner.publish()
    task = {"env_id": MAV, "obs_dim": 23, "act_dim": 4, "version": 1, "env_kwargs_pinned": pinned}
    meta = {"config": cfg.model_dump(mode="json"), "tasks": {"MAV-StringClimb-v0": task}}
    save_run_checkpoint(directory, {"MAV-StringClimb-v0": learner.state_dict()}, meta)
    return directory


def test_a_pinned_checkpoint_flies_its_own_cast_not_todays_defaults(tmp_path) -> None:
    """Its config says nothing of the envelope (today's default: the rig's), the pin says per step."""
    pinned = pinned_kwargs(make_vector_env(MAV, 1, config={"action": {"envelope": "per_step"}}))
    _, cfg, name = load_policy(_checkpoint(tmp_path / "pinned", pinned))
    assert name == "MAV-StringClimb-v0" and cfg.env.kwargs == pinned
    assert inner_task(make_vector_env(MAV, 1, **cfg.env.kwargs)).cfg.action.envelope == "per_step"
    _, plain, _ = load_policy(_checkpoint(tmp_path / "plain", None))  # an older checkpoint: its own kwargs
    assert plain.env.kwargs == {} and inner_task(make_vector_env(MAV, 1)).cfg.action.envelope == "rig"


def test_the_pin_replaces_only_the_named_tasks_kwargs(tmp_path) -> None:
    cfg = ExperimentConfig.model_validate(
        {"env": {"id": MAV, "kwargs": {"randomise": False}}, "agent": SMALL,
         "tasks": [{"name": "ship", "env": {"id": "tether/Ship-PathPlanning-v0"}, "agent": SMALL}]}
    )  # fmt: skip
    pinned = pinned_kwargs(make_vector_env("tether/Ship-PathPlanning-v0", 1, goal={"success_radius_m": 50.0}))
    learner = DDPGLearner(8, 1, cfg.agent)
    learner.publish()
    tasks = {"MAV-StringClimb-v0": {"obs_dim": 23, "act_dim": 4, "version": 1},
             "ship": {"obs_dim": 8, "act_dim": 1, "version": 1, "env_kwargs_pinned": pinned}}  # fmt: skip
    states = {"MAV-StringClimb-v0": DDPGLearner(23, 4, cfg.agent).state_dict(), "ship": learner.state_dict()}
    save_run_checkpoint(tmp_path / "c", states, {"config": cfg.model_dump(mode="json"), "tasks": tasks})
    _, loaded, name = load_policy(tmp_path / "c", "ship")
    assert name == "ship" and loaded.tasks[0].env.kwargs == pinned
    assert loaded.env.kwargs == {"randomise": False}  # the other task is left as it was


def test_every_shipped_policy_pins_its_env() -> None:
    """So the results table's flights do not move when a default does."""
    metas = sorted((ROOT / "deploy" / "policies").rglob("meta.json"))
    assert len(metas) >= 13
    for meta_path in metas:
        meta = json.loads(meta_path.read_text())
        for name, task in meta["tasks"].items():
            assert task.get("env_kwargs_pinned"), (meta_path, name)


def test_a_damaged_pin_is_refused_in_one_line_naming_the_file(tmp_path) -> None:
    from learner.checkpoint import CheckpointError

    with pytest.raises(CheckpointError) as err:
        load_policy(_checkpoint(tmp_path / "bad", ["not", "a", "mapping"]))  # type: ignore[arg-type]
    message = str(err.value)
    assert "\n" not in message and "meta.json" in message and "env_kwargs_pinned" in message, message
    assert "env.kwargs" in message, message


def test_a_pin_naming_a_field_this_version_lacks_is_refused_in_one_line(tmp_path) -> None:
    """A checkpoint written by another version: its pin builds no env here, and says so before a flight."""
    from learner.checkpoint import CheckpointError

    pinned = pinned_kwargs(make_vector_env(MAV, 1))
    pinned["config"]["action"]["gone_field"] = 1.0
    with pytest.raises(CheckpointError) as err:
        load_policy(_checkpoint(tmp_path / "old", pinned))
    message = str(err.value)
    assert "\n" not in message and "meta.json" in message and "env_kwargs_pinned" in message, message
    assert "gone_field" in message and MAV in message, message
