"""The actor's local copy of the policy network (CPU, one thread), refreshed from published weights."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from numpy.typing import NDArray

from learner.batch import PolicyWeights
from learner.networks import PolicyNet


class LocalPolicy:
    """Deterministic ``mu(s)`` in ``[-1, 1]`` on numpy arrays; ``version`` says which weights it holds."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: Sequence[int]) -> None:
        self.net = PolicyNet(obs_dim, act_dim, hidden)
        self.net.eval()
        self.obs_dim, self.act_dim = obs_dim, act_dim
        self.version = 0

    def act(self, obs: NDArray[np.floating]) -> NDArray[np.float32]:
        """Actions for a batch of observations, shape ``(N, act_dim)``."""
        with torch.no_grad():
            return self.net(torch.as_tensor(np.asarray(obs, np.float32))).numpy()

    def load(self, weights: PolicyWeights) -> None:
        """Install newer weights; non-finite (``FloatingPointError``) or ill-fitting (``ValueError``) weights
        are refused and the old ones kept."""
        weights.check_finite()
        own = self.net.state_dict()
        shapes = {k: tuple(np.shape(v)) for k, v in weights.params.items()}
        if shapes != {k: tuple(v.shape) for k, v in own.items()}:
            raise ValueError(f"weights v{weights.version} do not fit this policy's layers: {shapes}")
        self.net.load_state_dict({k: torch.from_numpy(np.array(v)) for k, v in weights.params.items()})
        self.version = weights.version
