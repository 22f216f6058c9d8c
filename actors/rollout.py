"""The one rollout step every acting loop shares: ``obs -> choose -> clip -> env action -> env.step -> Step``.

Training (:class:`actors.loop.ActingLoop`), evaluation, the scenario runs, the trajectory plots and the
rig (:func:`hardware_actor.actor.fly_episode`, through :class:`BatchOfOne`) all step a :class:`Rollout`;
each keeps its own bookkeeping around it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from envs.factory import BoxVectorEnv

Choose = Callable[[NDArray[np.floating], dict[str, Any]], NDArray[np.floating]]
"""Picks the normalised actions ``(N, act_dim)`` (clipped to ``[-1, 1]`` afterwards) for an observation
batch and the info that came with it (policy, policy plus noise, warm-up, script, pilot)."""

ActionBox = tuple[NDArray[np.number], NDArray[np.number]]
"""The env's action bounds ``(low, high)``; their dtype is the dtype of the env action."""


class Policy(Protocol):
    """A deterministic policy on observation batches (:class:`actors.policy.LocalPolicy`, a baseline)."""

    def act(self, obs: NDArray[np.floating]) -> NDArray[np.floating]:
        """Actions in ``[-1, 1]`` for a batch of observations, shape ``(N, act_dim)``."""


class VersionedPolicy(Policy, Protocol):
    """A policy that says which weights it acts with (0: none loaded, e.g. a scripted controller)."""

    version: int


def noise_free(policy: Policy) -> Choose:
    """Choose the policy's own actions (evaluation, scenarios, trajectories)."""
    return lambda obs, _info: policy.act(obs)


class BatchedEnv(Protocol):
    """What a rollout steps: ``N`` envs at once with same-step autoreset (a Gymnasium ``VectorEnv``)."""

    num_envs: int

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict]:
        """First observations of every env and the info."""

    def step(self, action: NDArray[np.floating]) -> tuple[Any, Any, Any, Any, dict]:
        """``(next_obs, reward, terminated, truncated, info)``, each batched over the ``N`` envs."""


def to_env_action(a: NDArray[np.floating], low: NDArray[np.number], high: NDArray[np.number]) -> NDArray:
    """Map a normalised action in ``[-1, 1]`` onto the env's ``[low, high]`` box."""
    return low + (np.clip(a, -1.0, 1.0) + 1.0) * 0.5 * (high - low)


def real_next_obs(next_obs: NDArray[np.floating], info: dict) -> NDArray[np.floating]:
    """The true ``s'`` of every env: the final observation where an episode just ended (same-step reset)."""
    if "_final_obs" not in info:
        return next_obs
    out = np.array(next_obs, copy=True)
    mask = info["_final_obs"]
    out[mask] = np.stack(info["final_obs"][mask])
    return out


def space_box(env: BoxVectorEnv) -> ActionBox:
    """The bounds of a vector env's single action space, in the space's own dtype."""
    return env.single_action_space.low, env.single_action_space.high


@dataclass(frozen=True)
class Step:
    """One step of ``N`` envs. ``action`` is the normalised action in ``[-1, 1]``; ``env_action`` what
    ``env.step`` got; ``next_obs`` the true ``s'`` (an ended episode's final observation, not the
    autoreset's first one, which :attr:`Rollout.obs` holds)."""

    obs: NDArray[np.floating]
    action: NDArray[np.floating]
    env_action: NDArray[np.floating]
    reward: NDArray[np.floating]
    next_obs: NDArray[np.floating]
    terminated: NDArray[np.bool_]
    truncated: NDArray[np.bool_]
    info: dict[str, Any]

    @property
    def done(self) -> NDArray[np.bool_]:
        """Which envs' episodes ended at this step."""
        return self.terminated | self.truncated


class Rollout:
    """Steps ``env`` with ``choose``. ``box`` maps the normalised action onto the env's bounds; ``None``
    for an env that takes the normalised action itself (the rig).

    Usage::

        rollout = Rollout(env, noise_free(policy), space_box(env))
        rollout.reset(seed=0)
        step = rollout.step()
    """

    def __init__(self, env: BatchedEnv, choose: Choose, box: ActionBox | None) -> None:
        self.env, self.choose, self.box = env, choose, box
        self.obs: NDArray[np.floating] | None = None  # what the next step acts on
        self.info: dict[str, Any] = {}  # the info that came with it

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> NDArray:
        """Start fresh episodes in every env; returns their first observations."""
        self.obs, self.info = self.env.reset(seed=seed, options=options)
        return self.obs

    def step(self) -> Step:
        """One step of every env (after :meth:`reset`)."""
        if self.obs is None:
            raise RuntimeError("Rollout.step before reset")
        obs = self.obs
        action = np.clip(self.choose(obs, self.info), -1.0, 1.0)
        env_action = action if self.box is None else to_env_action(action, *self.box)
        next_obs, reward, terminated, truncated, info = self.env.step(env_action)
        self.obs, self.info = next_obs, info
        s_next = real_next_obs(next_obs, info)
        return Step(obs, action, env_action, reward, s_next, terminated, truncated, info)


class BatchOfOne:
    """A single ``gym.Env`` as a batch of one for :class:`Rollout`: arrays gain a leading axis of 1, the
    info stays the env's own dict. No autoreset: the caller resets when the episode ends."""

    num_envs = 1

    def __init__(self, env: gym.Env) -> None:
        self.env = env

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict]:
        """The env's first observation as a batch of one, and its info."""
        obs, info = self.env.reset(seed=seed, options=options)
        return obs[None], info

    def step(self, action: NDArray[np.floating]) -> tuple[Any, Any, Any, Any, dict]:
        """Step the env with ``action[0]``; everything but the info comes back as a batch of one."""
        obs, reward, terminated, truncated, info = self.env.step(action[0])
        return obs[None], np.array([reward]), np.array([terminated]), np.array([truncated]), info
