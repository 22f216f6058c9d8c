"""The one batched-env machinery shared by the ship and the MAV.

A *task* owns the physics and the reward of ``N`` copies as numpy arrays (no Python loop over copies).
:class:`BatchedVectorEnv` turns a task into a Gymnasium ``VectorEnv`` (same-step autoreset, time-limit
truncation, action validation); :class:`SingleEnv` turns the same task with ``N = 1`` into a plain
``gymnasium.Env``. Both forms therefore share one implementation of every equation.

A task implements :class:`BatchTask`::

    task.reset(rows, rng)        # re-initialise the copies where rows is True
                                 # (called as reset(rows, rng, options=...) when env.reset got options)
    r, term, info = task.step(a) # advance every copy by one control period, a in [-1, 1]^(N, act_dim)
    obs = task.observe()         # (N, obs_dim) float32
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from envs.frame_stack import FrameStack

Info = dict[str, NDArray[Any]]


class BatchTask(Protocol):
    """Physics + reward of ``num_envs`` copies, stepped together."""

    num_envs: int

    @property
    def single_observation_space(self) -> spaces.Box:
        """One copy's observation box."""

    @property
    def single_action_space(self) -> spaces.Box:
        """One copy's action box."""

    def reset(self, rows: NDArray[np.bool_], rng: np.random.Generator) -> None:
        """Re-initialise the copies selected by ``rows`` (shape ``(N,)``)."""

    def step(self, action: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.bool_], Info]:
        """Advance all copies one control period; return reward, terminated and per-copy info arrays."""

    def observe(self) -> NDArray[np.float32]:
        """Current observation of every copy, shape ``(N, obs_dim)``."""


TaskFactory = Callable[[int], BatchTask]


def reset_task(
    task: BatchTask, rows: NDArray[np.bool_], rng: np.random.Generator, options: dict[str, Any] | None
) -> None:
    """``task.reset(rows, rng)``, forwarding non-empty ``env.reset(options=...)`` as ``options=``."""
    if options:
        task.reset(rows, rng, options=options)  # type: ignore[call-arg]  # only tasks that take options get them
    else:
        task.reset(rows, rng)


def validate_action(action: Any, num_envs: int, space: spaces.Box) -> NDArray[np.float64]:
    """Return ``action`` as a ``(num_envs, act_dim)`` float64 array clipped to the action box.

    Raises ``ValueError`` naming the problem for a wrong shape or a non-finite value, before any state
    is touched.
    """
    a = np.asarray(action, dtype=np.float64)
    expected = (num_envs, *space.shape)
    if a.shape != expected:
        if num_envs == 1 and a.shape == space.shape:
            a = a[None]
        else:
            raise ValueError(f"action has shape {a.shape}, expected {expected}")
    if not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(a))[0]
        raise ValueError(f"action contains a non-finite value at index {tuple(int(i) for i in bad)}")
    return np.clip(a, space.low, space.high)


class _Episodes:
    """Step counter and time limit of ``N`` episodes."""

    def __init__(self, num_envs: int, max_episode_steps: int) -> None:
        if max_episode_steps < 1:
            raise ValueError(f"max_episode_steps must be >= 1, got {max_episode_steps}")
        self.max_episode_steps = max_episode_steps
        self.steps = np.zeros(num_envs, np.int64)

    def advance(self, terminated: NDArray[np.bool_]) -> NDArray[np.bool_]:
        """Count one step; return ``truncated`` (time limit reached and not terminated)."""
        self.steps += 1
        return (self.steps >= self.max_episode_steps) & ~terminated


def _with_masks(info: Info, num_envs: int) -> dict[str, Any]:
    """Gymnasium's vector-info layout: every key gets a ``_key`` mask (all copies report every key)."""
    out: dict[str, Any] = {}
    for key, value in info.items():
        out[key] = value
        out[f"_{key}"] = np.ones(num_envs, bool)
    return out


class BatchedVectorEnv(VectorEnv):
    """A ``VectorEnv`` over a :class:`BatchTask`, with same-step autoreset.

    When a copy ends (terminated or truncated) it is reset inside the same ``step``; the returned
    observation is the new episode's first one and the last one is in ``info["final_obs"]`` (rows
    selected by ``info["_final_obs"]``), as Gymnasium's ``SAME_STEP`` mode specifies.
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(self, task: BatchTask, *, max_episode_steps: int) -> None:
        self.task = task
        self.num_envs = task.num_envs
        self.single_observation_space = task.single_observation_space
        self.single_action_space = task.single_action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._episodes = _Episodes(self.num_envs, max_episode_steps)
        self.render_mode = None

    @property
    def max_episode_steps(self) -> int:
        """The time limit: an episode is truncated after this many steps."""
        return self._episodes.max_episode_steps

    def reset(
        self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Reset every copy; ``seed`` seeds the one generator all copies draw from."""
        super().reset(seed=seed if not isinstance(seed, list) else seed[0])
        reset_task(self.task, np.ones(self.num_envs, bool), self.np_random, options)
        self._episodes.steps[:] = 0
        return self.task.observe(), {}

    def step(
        self, actions: Any
    ) -> tuple[
        NDArray[np.float32], NDArray[np.float64], NDArray[np.bool_], NDArray[np.bool_], dict[str, Any]
    ]:
        """Step every copy; finished copies are reset in the same call (see class docstring)."""
        a = validate_action(actions, self.num_envs, self.task.single_action_space)
        reward, terminated, info = self.task.step(a)
        truncated = self._episodes.advance(terminated)
        obs = self.task.observe()
        out = _with_masks(info, self.num_envs)
        done = terminated | truncated
        if done.any():
            out["final_obs"] = obs.copy()
            out["_final_obs"] = done
            self.task.reset(done, self.np_random)
            self._episodes.steps[done] = 0
            obs = self.task.observe()
        return obs, reward, terminated, truncated, out


def inner_task(env: VectorEnv) -> BatchTask:
    """The task behind a :func:`register_task` vector env, under any frame stack; ``TypeError`` for any
    other env (e.g. a Gymnasium ``SyncVectorEnv``)."""
    base = env.unwrapped
    if not isinstance(base, BatchedVectorEnv):
        raise TypeError(f"{type(base).__name__} is not a batched task env")
    task = base.task
    while isinstance(task, FrameStack):
        task = task.task
    return task


def pinned_kwargs(env: VectorEnv) -> dict[str, Any] | None:
    """Keyword arguments that rebuild ``env`` as it is whatever the defaults become (its task's whole
    resolved config, its frame stack and its time limit), for a checkpoint to keep; None for an env that
    is not a batched task that can say so (a Gymnasium ``SyncVectorEnv``)."""
    base = env.unwrapped
    if not isinstance(base, BatchedVectorEnv):
        return None
    task, stack = base.task, {}
    if isinstance(task, FrameStack):
        stack = {"frame_stack": task.frames, "frame_spacing": task.spacing}
        task = task.task
    pin = getattr(task, "pinned_kwargs", None)
    if pin is None:
        return None
    return {**pin(), **stack, "max_episode_steps": base.max_episode_steps}


class SingleEnv(gym.Env):
    """A plain ``gymnasium.Env`` over a one-copy :class:`BatchTask` (same equations as the vector form)."""

    metadata = {"render_modes": []}

    def __init__(self, task: BatchTask, *, max_episode_steps: int) -> None:
        if task.num_envs != 1:
            raise ValueError(f"SingleEnv needs a task with num_envs=1, got {task.num_envs}")
        self.task = task
        self.observation_space = task.single_observation_space
        self.action_space = task.single_action_space
        self._episodes = _Episodes(1, max_episode_steps)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Start a new episode."""
        super().reset(seed=seed)
        reset_task(self.task, np.ones(1, bool), self.np_random, options)
        self._episodes.steps[:] = 0
        return self.task.observe()[0], {}

    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Advance one control period."""
        a = validate_action(action, 1, self.task.single_action_space)
        reward, terminated, info = self.task.step(a)
        truncated = self._episodes.advance(terminated)
        info_one = {k: (v[0].item() if np.ndim(v[0]) == 0 else v[0]) for k, v in info.items()}
        return self.task.observe()[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), info_one


def register_task(env_id: str, make_task: Callable[..., BatchTask], *, max_episode_steps: int) -> None:
    """Register ``env_id`` with a single-env and a native vector entry point built from ``make_task``.

    ``make_task(num_envs, **kwargs)`` builds the task; ``gym.make(env_id, **kwargs)`` and
    ``gym.make_vec(env_id, num_envs, vectorization_mode="vector_entry_point", **kwargs)`` both work.
    Both also take ``frame_stack`` and ``frame_spacing`` (:class:`envs.frame_stack.FrameStack`).
    """

    def build(num_envs: int, frame_stack: int = 1, frame_spacing: int = 1, **kwargs: Any) -> BatchTask:
        task = make_task(num_envs, **kwargs)
        if frame_stack == 1 and frame_spacing == 1:
            return task
        return FrameStack(task, frames=frame_stack, spacing=frame_spacing)

    def single(max_episode_steps: int = max_episode_steps, **kwargs: Any) -> SingleEnv:
        return SingleEnv(build(1, **kwargs), max_episode_steps=max_episode_steps)

    def vector(
        num_envs: int = 1, max_episode_steps: int = max_episode_steps, **kwargs: Any
    ) -> BatchedVectorEnv:
        return BatchedVectorEnv(build(num_envs, **kwargs), max_episode_steps=max_episode_steps)

    if env_id in gym.registry:
        return
    gym.register(id=env_id, entry_point=single, vector_entry_point=vector, disable_env_checker=True)
