"""Exploration noise on the actor side: Ornstein-Uhlenbeck (default, as Lillicrap et al.) or Gaussian."""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field


class NoiseConfig(BaseModel):
    """``dx = theta (mu - x) dt + sigma sqrt(dt) dW`` for OU; ``N(0, sigma)`` for Gaussian."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    kind: Literal["ou", "gaussian", "none"] = "ou"
    sigma: float = Field(0.2, ge=0)
    theta: float = Field(0.15, ge=0)
    dt: float = Field(1.0, gt=0)


class ActionNoise:
    """Per-env, per-dimension exploration noise for ``num_envs`` parallel envs."""

    def __init__(self, cfg: NoiseConfig, num_envs: int, act_dim: int, rng: np.random.Generator) -> None:
        self.cfg, self.rng = cfg, rng
        self.state = np.zeros((num_envs, act_dim))

    def sample(self) -> NDArray[np.float64]:
        """Next noise sample, shape ``(num_envs, act_dim)``."""
        c = self.cfg
        if c.kind == "none":
            return np.zeros_like(self.state)
        white = self.rng.standard_normal(self.state.shape)
        if c.kind == "gaussian":
            return c.sigma * white
        self.state += c.theta * (0.0 - self.state) * c.dt + c.sigma * np.sqrt(c.dt) * white
        return self.state.copy()

    def reset(self, rows: NDArray[np.bool_]) -> None:
        """Restart the OU process of the envs whose episode just ended."""
        self.state[rows] = 0.0
