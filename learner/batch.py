"""The data that crosses the actor -> replay -> learner boundary."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Literal

import numpy as np
from numpy.typing import NDArray

Source = Literal["sim", "real", "demo"]
SOURCES: tuple[Source, ...] = ("sim", "real", "demo")
SCALAR_FIELDS = ("source", "actor_id")  # one per batch; every other TransitionBatch field is one per row


@dataclass(frozen=True)
class TransitionBatch:
    """``B`` transitions from one actor.

    ``action`` is always the normalised action in ``[-1, 1]``. ``reward`` is ``(B,)``, or ``(B, k)`` for a
    task whose learner has one critic head per objective. ``terminated`` stops bootstrapping;
    ``truncated`` (time limit) does not. ``discount`` is the factor applied to the bootstrap value
    (``gamma ** k`` for a ``k``-step return folded into ``reward``; ``gamma`` for 1-step).
    """

    obs: NDArray[np.float32]
    action: NDArray[np.float32]
    reward: NDArray[np.float32]
    next_obs: NDArray[np.float32]
    terminated: NDArray[np.bool_]
    truncated: NDArray[np.bool_]
    discount: NDArray[np.float32]
    source: Source
    actor_id: str
    policy_version: NDArray[np.int64]

    def __len__(self) -> int:
        return int(self.reward.shape[0])

    def validate(self, obs_dim: int | None = None, act_dim: int | None = None, reward_dim: int = 0) -> None:
        """Raise ``ValueError`` naming the field if shapes disagree or any value is not finite."""
        n = len(self)
        if self.source not in SOURCES:
            raise ValueError(f"source must be one of {SOURCES}, got {self.source!r}")
        for name, want in (("obs", obs_dim), ("next_obs", obs_dim), ("action", act_dim)):
            arr = getattr(self, name)
            if arr.ndim != 2 or arr.shape[0] != n or (want is not None and arr.shape[1] != want):
                raise ValueError(f"{name} has shape {arr.shape}, expected ({n}, {want if want else 'D'})")
        want_reward = (n, reward_dim) if reward_dim else (n,)
        if self.reward.shape != want_reward:
            raise ValueError(f"reward has shape {self.reward.shape}, expected {want_reward}")
        for name in ("terminated", "truncated", "discount", "policy_version"):
            if getattr(self, name).shape != (n,):
                raise ValueError(f"{name} has shape {getattr(self, name).shape}, expected ({n},)")
        for name in ("obs", "action", "reward", "next_obs", "discount"):
            arr = getattr(self, name)
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} contains NaN or Inf ({int((~np.isfinite(arr)).sum())} values)")
        if np.any(np.abs(self.action) > 1.0 + 1e-6):
            raise ValueError("action outside [-1, 1]: actors must store the normalised action")

    def arrays(self) -> dict[str, NDArray[np.generic]]:
        """The per-transition arrays by field name (everything but ``source`` and ``actor_id``)."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name not in SCALAR_FIELDS}

    @staticmethod
    def concat(batches: list[TransitionBatch]) -> TransitionBatch:
        """Join batches of the same source and actor."""
        first = batches[0]
        arrays = {k: np.concatenate([b.arrays()[k] for b in batches]) for k in first.arrays()}
        return TransitionBatch(source=first.source, actor_id=first.actor_id, **arrays)


@dataclass(frozen=True)
class SampleBatch:
    """A training batch drawn from replay: the transitions plus replay ``keys`` and importance ``weights``."""

    obs: NDArray[np.float32]
    action: NDArray[np.float32]
    reward: NDArray[np.float32]
    next_obs: NDArray[np.float32]
    terminated: NDArray[np.bool_]
    discount: NDArray[np.float32]
    weights: NDArray[np.float32]
    keys: NDArray[np.int64]
    source_index: NDArray[np.int8]
    policy_version: NDArray[np.int64]

    def __len__(self) -> int:
        return int(self.reward.shape[0])


@dataclass(frozen=True)
class PolicyWeights:
    """A versioned, flat copy of the actor network's parameters as numpy arrays."""

    version: int
    params: dict[str, NDArray[np.float32]]

    def check_finite(self) -> None:
        """Raise ``FloatingPointError`` naming the first parameter that holds NaN or Inf."""
        for name, value in self.params.items():
            if not np.all(np.isfinite(value)):
                raise FloatingPointError(f"weights v{self.version}: parameter {name!r} is not finite")
