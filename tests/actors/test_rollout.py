"""The shared rollout step: clip, map onto the env's box, step, and the true s' across a same-step reset."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from actors.rollout import BatchOfOne, Rollout


class TwoCounters:
    """Two envs counting steps; env 0 ends at its second step and resets in the same step."""

    num_envs = 2

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict]:
        self.t = 0
        return np.zeros((2, 1)), {"at": "reset"}

    def step(self, action: np.ndarray) -> tuple[Any, Any, Any, Any, dict]:
        self.t += 1
        self.got = action
        ended = np.array([self.t == 2, False])
        obs = np.full((2, 1), float(self.t))
        info: dict[str, Any] = {"at": self.t}
        if ended.any():
            info["final_obs"], info["_final_obs"] = obs.copy(), ended
            obs[ended] = -1.0  # the new episode's first observation
        return obs, np.ones(2), ended, np.zeros(2, bool), info


def test_actions_are_clipped_then_mapped_onto_the_box_and_the_chooser_sees_the_obs_info():
    seen = []

    def choose(obs: np.ndarray, info: dict) -> np.ndarray:
        seen.append(info["at"])
        return np.array([[2.0, -0.5], [-3.0, 0.0]])

    env = TwoCounters()
    rollout = Rollout(env, choose, (np.array([0.0, 10.0]), np.array([2.0, 20.0])))
    rollout.reset()
    s = rollout.step()
    np.testing.assert_array_equal(s.action, [[1.0, -0.5], [-1.0, 0.0]])
    np.testing.assert_array_equal(s.env_action, [[2.0, 12.5], [0.0, 15.0]])
    assert env.got is s.env_action
    rollout.step()
    assert seen == ["reset", 1]


def test_next_obs_is_the_final_observation_and_the_next_step_acts_on_the_reset_one():
    rollout = Rollout(TwoCounters(), lambda obs, _: np.zeros((2, 1)), None)
    rollout.reset()
    first = rollout.step()
    np.testing.assert_array_equal(first.next_obs, [[1.0], [1.0]])
    ended = rollout.step()
    np.testing.assert_array_equal(ended.done, [True, False])
    np.testing.assert_array_equal(ended.obs, [[1.0], [1.0]])
    np.testing.assert_array_equal(ended.next_obs, [[2.0], [2.0]])  # s' of the ended episode
    np.testing.assert_array_equal(rollout.obs, [[-1.0], [2.0]])  # what the next step acts on


def test_a_step_before_reset_is_refused():
    with pytest.raises(RuntimeError, match="before reset"):
        Rollout(TwoCounters(), lambda obs, _: obs, None).step()


class Echo(gym.Env):
    """A single env whose observation is the action it got."""

    observation_space = spaces.Box(-1.0, 1.0, (2,), np.float64)
    action_space = spaces.Box(-1.0, 1.0, (2,), np.float64)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict]:
        return np.zeros(2), {"obs_raw": np.zeros(2)}

    def step(self, action: np.ndarray) -> tuple[Any, float, bool, bool, dict]:
        return np.array(action), 0.5, True, False, {"obs_raw": np.array(action)}


def test_a_single_env_is_a_batch_of_one_and_without_a_box_gets_the_normalised_action_unchanged():
    tiny = np.array([[1e-20, -0.3]])  # (a + 1) rounds 1e-20 away: no mapping may touch it
    rollout = Rollout(BatchOfOne(Echo()), lambda obs, info: tiny, None)
    np.testing.assert_array_equal(rollout.reset(), [[0.0, 0.0]])
    s = rollout.step()
    assert s.next_obs[0, 0] == 1e-20 and s.obs.shape == (1, 2)
    np.testing.assert_array_equal(s.reward, [0.5])
    np.testing.assert_array_equal(s.done, [True])
    assert s.info["obs_raw"].shape == (2,)  # the env's own info, not batched
