"""The policy (actor) and Q (critic) MLPs, shaped per task as the reference documents give them."""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import nn


def _mlp(sizes: Sequence[int]) -> list[nn.Module]:
    layers: list[nn.Module] = []
    for i in range(len(sizes) - 1):
        layers += [nn.Linear(sizes[i], sizes[i + 1]), nn.ReLU()]
    return layers


class PolicyNet(nn.Module):
    """Deterministic policy ``mu(s)``: ReLU hidden layers, ``tanh`` output in ``[-1, 1]``."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: Sequence[int]) -> None:
        super().__init__()
        self.net = nn.Sequential(*_mlp([obs_dim, *hidden]), nn.Linear(hidden[-1], act_dim), nn.Tanh())

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Action for each row of ``obs``."""
        return self.net(obs)


class QNet(nn.Module):
    """``Q(s, a)`` with ``heads`` outputs (one per reward objective); the action enters at ``action_layer``.

    ``action_layer=0`` concatenates state and action at the input (the MAV report); ``action_layer=1``
    feeds the action into the second layer (Lillicrap et al. and the ship thesis).
    """

    def __init__(
        self, obs_dim: int, act_dim: int, hidden: Sequence[int], action_layer: int = 0, heads: int = 1
    ) -> None:
        super().__init__()
        if not 0 <= action_layer < len(hidden):
            raise ValueError(f"action_layer must be in [0, {len(hidden) - 1}], got {action_layer}")
        self.action_layer = action_layer
        widths = [obs_dim, *hidden]
        self.layers = nn.ModuleList(
            nn.Linear(widths[i] + (act_dim if i == action_layer else 0), widths[i + 1])
            for i in range(len(hidden))
        )
        self.out = nn.Linear(hidden[-1], heads)

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """Q-values, shape ``(B, heads)``."""
        x = obs
        for i, layer in enumerate(self.layers):
            if i == self.action_layer:
                x = torch.cat([x, action], dim=-1)
            x = torch.relu(layer(x))
        return self.out(x)
