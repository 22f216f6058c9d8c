"""The registered ship tasks: Gymnasium conformance, rewards, termination, scenarios and bad input."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pydantic import ValidationError

import envs  # noqa: F401  (registers tether/*)
from envs.ship import DEFAULTS, make_task
from envs.ship.scenarios import suite
from envs.ship.state_layout import HEADING, POSITION, SHAFT

IDS = sorted(DEFAULTS)
PATH, OBSTACLE, DOCKING = (
    "tether/Ship-PathPlanning-v0",
    "tether/Ship-ObstacleAvoidance-v0",
    "tether/Ship-Docking-v0",
)
WALL_AHEAD = {"name": "wall", "start": {"x": 0, "y": 0}, "target": {"x": 3000, "y": 0},
              "obstacles": [[300.0, -500.0, 300.0, 500.0]]}  # fmt: skip


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes_without_warnings(env_id: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(env_id).unwrapped, skip_render_check=True)


@pytest.mark.parametrize("env_id", IDS)
def test_vector_env_steps_and_reward_is_weighted_vector(env_id: str) -> None:
    venv = gym.make_vec(env_id, num_envs=16, vectorization_mode="vector_entry_point", max_episode_steps=3)
    task = venv.unwrapped.task if hasattr(venv, "unwrapped") else venv.task
    obs, _ = venv.reset(seed=3)
    assert obs.shape == (16, len(task.observation_names)) and obs.dtype == np.float32
    for k in range(3):
        obs, reward, term, trunc, info = venv.step(np.random.default_rng(k).uniform(-1, 1, (16, 1)))
    assert trunc.all() and not term.any() and info["_final_obs"].all()
    vec = info["reward_vector"]
    assert vec.shape == (16, len(task.objective_names))
    np.testing.assert_allclose(reward, vec @ task.objective_weights)
    for i, name in enumerate(task.objective_names):
        np.testing.assert_array_equal(info[f"reward_{name}"], vec[:, i])


def test_nested_config_fields_merge_onto_the_tasks_defaults() -> None:
    from envs.ship import task_config

    cfg = task_config(DOCKING, obstacles={"range_m": 1500.0}, goal={"direction_weight": 0.3})
    assert cfg.obstacles.layouts == ("piers",) and cfg.obstacles.range_m == 1500.0  # docking's own layouts
    assert cfg.goal.terminate_on_success and cfg.goal.success_bonus == 100.0
    assert cfg.goal.direction_weight == 0.3
    sensors = [{"name": "bow", "x_m": 87.5, "y_m": 0.0, "angle_deg": 0.0}]
    only_bow = task_config(OBSTACLE, obstacles={"sensors": sensors}).obstacles.sensors
    assert [s.name for s in only_bow] == ["bow"]  # a list replaces the default list
    assert task_config(DOCKING, config={"obstacles": None}, goal={}).obstacles is None  # None clears a part


def test_docking_objectives_and_custom_weights() -> None:
    task = make_task(DOCKING, 4, weights={"goal": 2.0, "obstacle": 0.5})
    assert task.objective_names == ("goal", "direction", "obstacle", "contact", "leave_map")
    np.testing.assert_array_equal(task.objective_weights, [2.0, 1.0, 0.5, 1.0, 1.0])
    with pytest.raises(ValueError, match=r"unknown objective\(s\) \['speed'\]"):
        make_task(DOCKING, 1, weights={"speed": 1.0})


@pytest.mark.parametrize(
    ("fields", "field"),
    [
        ({"ship": {"control_period_s": -1.0}}, "control_period_s"),
        ({"ship": {"control_period_s": 0.25}}, "whole multiple of substep_s"),
        ({"ship": {"start": {"speed_mps": (0.0, 5.0)}}}, "speed_mps"),
        ({"ship": {"shaft_range_rpm": (10.0, 200.0)}}, "shaft_range_rpm"),
        ({"goal": {"covariance_m2": ((1.0, 2.0), (2.0, 1.0))}}, "covariance_m2"),
        ({"obstacles": {"sensors": ()}}, "sensors"),
        ({"ship": {"no_such_field": 1}}, "no_such_field"),
    ],
)
def test_invalid_config_names_the_field(fields: dict, field: str) -> None:
    with pytest.raises(ValidationError, match=field):
        make_task(DOCKING, 1, **fields)


def test_nan_action_rejected_before_integration() -> None:
    env = gym.make(PATH)
    env.reset(seed=0)
    before = env.unwrapped.task.x.copy()
    with pytest.raises(ValueError, match="non-finite"):
        env.step(np.array([np.nan], np.float32))
    np.testing.assert_array_equal(env.unwrapped.task.x, before)


def test_seed_scenario_observation_and_rewards() -> None:
    env = gym.make(PATH)
    ahead = next(s for s in suite("ship-seed") if s.name == "ahead")
    obs, _ = env.reset(seed=0, options={"scenario": ahead})
    names = env.unwrapped.task.observation_names
    o = dict(zip(names, obs, strict=True))
    assert (o["x_err"], o["y_err"], o["d_dot"], o["psi_err"], o["u"]) == pytest.approx((1.5, 0, -1, 0, 1))
    _, reward, term, _, info = env.step(np.zeros(1))
    assert info["reward_direction"] > 0.49 and info["distance_m"] < 1500 - 6.9 and not term
    assert reward == pytest.approx(info["reward_goal"] + info["reward_direction"])


def test_random_starts_cover_all_headings_and_targets_all_bearings() -> None:
    task = make_task(PATH, 2048)
    task.reset(np.ones(2048, bool), np.random.default_rng(0))
    psi = task.x[:, HEADING]
    err = task.target - task.x[:, POSITION]
    assert np.histogram(psi, bins=8, range=(-np.pi, np.pi))[0].min() > 150
    assert np.histogram(np.arctan2(err[:, 1], err[:, 0]), bins=8, range=(-np.pi, np.pi))[0].min() > 150
    assert np.hypot(*err.T).min() >= 500 and np.hypot(*err.T).max() <= 3000


def test_sensor_penalty_and_contact_terminates() -> None:
    env = gym.make(DOCKING)
    obs, _ = env.reset(seed=0, options={"scenario": WALL_AHEAD})
    task = env.unwrapped.task
    front = task.observation_names.index("sensor_front")
    assert obs[front] == pytest.approx((300 - 87.5) / 500)
    steps = 0
    while steps < 60:
        steps += 1
        _, _, term, _, info = env.step(np.zeros(1))
        if term:
            break
    assert term and info["contact"] and info["reward_contact"] == -10.0 and 25 <= steps <= 35
    assert info["reward_obstacle_front"] < -0.5 and info["reward_obstacle_back"] == 0.0
    assert info["reward_obstacle"] == pytest.approx(sum(info[f"reward_obstacle_{s}"] for s in
                                                        ("front", "back", "left", "right")))  # fmt: skip


def test_leaving_the_map_terminates_with_penalty() -> None:
    env = gym.make(OBSTACLE, ship={"map_half_size_m": 1000.0})
    edge = {"name": "edge", "start": {"x": 995, "y": 0, "u": 8}, "target": {"x": 0, "y": 0}}
    env.reset(seed=0, options={"scenario": edge})
    _, reward, term, _, info = env.step(np.zeros(1))
    assert term and info["out_of_map"] and info["reward_leave_map"] == -10.0 and reward <= -10.0


def test_vector_scenarios_one_per_copy_and_validation() -> None:
    venv = gym.make_vec(PATH, num_envs=3, vectorization_mode="vector_entry_point")
    venv.reset(seed=0, options={"scenario": suite("ship-seed")})
    task = venv.unwrapped.task if hasattr(venv, "unwrapped") else venv.task
    np.testing.assert_array_equal(task.target, [[1500, 500], [1500, 1500], [1500, 2500]])
    with pytest.raises(ValueError, match="got 2 scenarios for 3 envs"):
        venv.reset(options={"scenario": suite("ship-seed")[:2]})
    with pytest.raises(ValueError, match="obstacles"):
        venv.reset(options={"scenario": WALL_AHEAD})
    with pytest.raises(ValidationError, match=r"start\.u"):
        venv.reset(options={"scenario": {**WALL_AHEAD, "obstacles": [], "start": {"x": 0, "y": 0, "u": -1}}})


def test_shaft_control_adds_an_action() -> None:
    env = gym.make(PATH, ship={"control_shaft": True})
    assert env.action_space.shape == (2,)
    env.reset(seed=0, options={"scenario": suite("ship-seed")[1]})
    for _ in range(30):
        obs, *_ = env.step(np.array([0.0, -1.0]))
    n_rpm = env.unwrapped.task.x[0, SHAFT]
    assert 20.0 < n_rpm < 40.0 and obs[env.unwrapped.task.observation_names.index("shaft")] == pytest.approx(
        n_rpm / 160, rel=1e-6
    )


def test_docking_ends_at_the_berth_with_its_bonus() -> None:
    berth = {"name": "berth", "start": {"x": 0, "y": 0}, "target": {"x": 400, "y": 0},
             "obstacles": [[600.0, -500.0, 600.0, 500.0]]}  # fmt: skip
    env = gym.make(DOCKING, ship={"control_period_s": 5.0})
    env.reset(seed=0, options={"scenario": berth})
    for _ in range(20):
        _, reward, term, _, info = env.step(np.zeros(1))
        if term:
            break
    assert term and info["success"] and not info["contact"] and info["distance_m"] < 100.0
    assert info["reward_goal"] > 100.0 and reward > 100.0  # the bonus on top of the Gaussian's peak
    path = gym.make(PATH, ship={"control_period_s": 5.0})  # path planning keeps going past the target
    path.reset(seed=0, options={"scenario": {**berth, "obstacles": []}})
    hits = 0
    for _ in range(20):
        _, reward, term, _, info = path.step(np.zeros(1))
        hits += bool(info["success"])
        assert not term and reward < 2.0  # Gaussian peak 1 + direction term ~0.5, no bonus
    assert hits >= 2
