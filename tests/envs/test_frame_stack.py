"""``env.kwargs.frame_stack``: the last k observations, spacing steps apart, reset with each episode."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from envs.factory import make_vector_env

SHIP = "tether/Ship-ObstacleAvoidance-v0"


def _rollout(env: gym.vector.VectorEnv, steps: int, seed: int = 3) -> tuple[list[np.ndarray], list[dict]]:
    obs, _ = env.reset(seed=seed)
    seen, infos = [obs], []
    rng = np.random.default_rng(0)
    for _ in range(steps):
        obs, _, _, _, info = env.step(rng.uniform(-1, 1, (env.num_envs, 1)))
        seen.append(obs)
        infos.append(info)
    return seen, infos


def test_the_stack_holds_the_inner_observations_newest_first_spacing_steps_apart():
    plain = make_vector_env(SHIP, 4, max_episode_steps=50)
    stacked = make_vector_env(SHIP, 4, max_episode_steps=50, frame_stack=3, frame_spacing=2)
    d = plain.single_observation_space.shape[0]
    assert stacked.single_observation_space.shape == (3 * d,)
    assert np.array_equal(
        stacked.single_observation_space.low, np.tile(plain.single_observation_space.low, 3)
    )
    inner, _ = _rollout(plain, 12)
    outer, _ = _rollout(stacked, 12)
    for t in range(12):
        for k in range(3):
            lagged = inner[max(t - 2 * k, 0)]  # before the episode's start: its first observation
            assert np.array_equal(outer[t][:, k * d : (k + 1) * d], lagged), (t, k)
    assert not np.array_equal(outer[12][:, :d], outer[12][:, d : 2 * d])  # the frames do differ


def test_a_new_episode_starts_with_its_first_observation_in_every_frame():
    stacked = make_vector_env(SHIP, 2, max_episode_steps=5, frame_stack=4)
    d = stacked.task.task.single_observation_space.shape[0]
    seen, infos = _rollout(stacked, 5)
    assert infos[-1]["_final_obs"].all()  # the time limit ended both episodes at step 5
    first = seen[-1].reshape(2, 4, d)
    assert all(np.array_equal(first[:, k], first[:, 0]) for k in range(4))
    final = infos[-1]["final_obs"].reshape(2, 4, d)  # the last stack of the old episode, not the new one
    assert np.array_equal(final[:, 1], seen[-2].reshape(2, 4, d)[:, 0])
    assert not np.array_equal(final[:, 0], first[:, 0])


def test_the_inner_tasks_state_and_config_stay_reachable_and_the_single_env_stacks_too():
    stacked = make_vector_env(SHIP, 2, frame_stack=2)
    assert stacked.task.config.ship.control_period_s > 0 and stacked.task.x.shape[0] == 2
    single = gym.make(SHIP, frame_stack=2)
    obs, _ = single.reset(seed=0)
    assert (
        obs.shape
        == single.observation_space.shape
        == (2 * stacked.task.task.single_observation_space.shape[0],)
    )


def test_inner_task_is_the_ship_task_under_any_stack_and_refuses_a_gymnasium_env():
    from envs.batched import inner_task
    from envs.ship import ShipTask

    plain, stacked = make_vector_env(SHIP, 2), make_vector_env(SHIP, 2, frame_stack=3)
    assert isinstance(inner_task(plain), ShipTask) and inner_task(plain) is plain.task
    assert isinstance(inner_task(stacked), ShipTask) and inner_task(stacked) is stacked.task.task
    with pytest.raises(TypeError, match="SyncVectorEnv is not a batched task env"):
        inner_task(make_vector_env("Pendulum-v1", 1))


@pytest.mark.parametrize(
    "kwargs",
    [{"frame_stack": 0}, {"frame_stack": 2, "frame_spacing": 0}, {"frame_stack": 2.5}],
)
def test_a_stack_below_one_is_refused_by_name(kwargs):
    with pytest.raises(ValueError, match="frame_stack and frame_spacing must be whole numbers >= 1"):
        make_vector_env(SHIP, 2, **kwargs)


def test_scenario_evaluation_and_the_rerun_scene_see_the_ship_under_the_stack():
    from actors.rerun_log.scenes import painter_for
    from actors.rerun_log.ship_scene import ShipPainter
    from actors.scenario_eval import run_scenarios
    from distributed.config import TaskConfig
    from distributed.evaluation import load_eval_scenarios
    from envs.ship.baselines import HoldRudder
    from envs.ship.scenarios import layout_scenarios

    kwargs = {"max_episode_steps": 120, "ship": {"control_period_s": 5.0}, "frame_stack": 2}
    suite = layout_scenarios(4, seed=5)
    plain, _ = run_scenarios(
        SHIP, {k: v for k, v in kwargs.items() if k != "frame_stack"}, HoldRudder(0.3), suite
    )
    stacked, _ = run_scenarios(SHIP, kwargs, HoldRudder(0.3), suite)
    assert stacked == plain  # the same ship, the same layouts: only the observation differs
    assert isinstance(painter_for(make_vector_env(SHIP, 2, **kwargs)), ShipPainter)
    suite_file = Path(__file__).resolve().parents[2] / "envs/ship/suites/ship_layouts_val100.json"
    task = TaskConfig.model_validate(
        {"env": {"id": SHIP, "kwargs": kwargs}, "eval_scenarios": str(suite_file)}
    )
    assert len(load_eval_scenarios(task)) == 100  # a stacked ship env is still a ship env
