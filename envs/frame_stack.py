"""A memory of past observations for any :class:`envs.batched.BatchTask` (``env.kwargs.frame_stack``).

``FrameStack(task, frames=k, spacing=s)`` observes ``[o_t, o_{t-s}, ..., o_{t-(k-1)s}]`` concatenated,
newest first. A copy that is reset starts its history filled with its first observation, so a new
episode never sees the last one's frames. Everything else (physics state, config) is the inner task's.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

if TYPE_CHECKING:  # envs.batched builds FrameStack; import it only for the type names
    from envs.batched import BatchTask, Info


class FrameStack:
    """``task`` with its observation replaced by its last ``frames`` observations, ``spacing`` steps apart."""

    def __init__(self, task: BatchTask, *, frames: int, spacing: int = 1) -> None:
        if not all(isinstance(v, int) and v >= 1 for v in (frames, spacing)):
            raise ValueError(
                f"frame_stack and frame_spacing must be whole numbers >= 1, got {frames!r} and {spacing!r}"
            )
        self.task, self.frames, self.spacing = task, frames, spacing
        self.num_envs = task.num_envs
        self.single_action_space = task.single_action_space
        inner = task.single_observation_space
        self.single_observation_space = spaces.Box(
            np.tile(inner.low, frames), np.tile(inner.high, frames), dtype=inner.dtype
        )
        # ring of the last (frames - 1) * spacing + 1 observations, newest at index 0
        self._history = np.zeros((task.num_envs, (frames - 1) * spacing + 1, *inner.shape), np.float32)

    def __getattr__(self, name: str) -> Any:
        """The inner task's attributes (its state arrays and config), for evaluators and plots."""
        if name == "task":  # not set yet (e.g. while unpickling): no inner task to ask
            raise AttributeError(name)
        return getattr(self.task, name)

    def reset(self, rows: NDArray[np.bool_], rng: np.random.Generator, **options: Any) -> None:
        """Reset the inner task's ``rows`` and fill their history with their first observation."""
        self.task.reset(rows, rng, **options)
        self._history[rows] = self.task.observe()[rows][:, None]

    def step(self, action: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.bool_], Info]:
        """Step the inner task and push its new observation into every copy's history."""
        reward, terminated, info = self.task.step(action)
        self._history = np.roll(self._history, 1, axis=1)
        self._history[:, 0] = self.task.observe()
        return reward, terminated, info

    def observe(self) -> NDArray[np.float32]:
        """``(N, frames * obs_dim)``: the newest observation first, then one every ``spacing`` steps back."""
        return self._history[:, :: self.spacing].reshape(self.num_envs, -1)


def base_task(task: Any) -> Any:
    """The task under any :class:`FrameStack` (the task itself if it stacks no frames)."""
    while isinstance(task, FrameStack):
        task = task.task
    return task
