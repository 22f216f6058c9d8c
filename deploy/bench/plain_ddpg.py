"""The baseline of ``tether bench learner``: a textbook eager DDPG update, as a tutorial writes it."""

from __future__ import annotations

import copy
from collections.abc import Sequence
from itertools import pairwise

import torch
from torch import nn

from learner.batch import SampleBatch


def _mlp(sizes: Sequence[int], out: nn.Module | None = None) -> nn.Sequential:
    layers: list[nn.Module] = []
    for i, o in pairwise(sizes[:-1]):
        layers += [nn.Linear(i, o), nn.ReLU()]
    layers.append(nn.Linear(sizes[-2], sizes[-1]))
    return nn.Sequential(*layers, *([out] if out is not None else []))


class PlainDDPG:
    """Actor, critic (state and action concatenated at the input), their targets, default Adam."""

    def __init__(
        self, obs_dim: int, act_dim: int, hidden: Sequence[int], gamma: float = 0.99, tau: float = 0.005
    ) -> None:
        self.actor = _mlp([obs_dim, *hidden, act_dim], nn.Tanh())
        self.critic = _mlp([obs_dim + act_dim, *hidden, 1])
        self.actor_target, self.critic_target = copy.deepcopy(self.actor), copy.deepcopy(self.critic)
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=1e-3)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=1e-3)
        self.gamma, self.tau = gamma, tau

    def update(self, b: SampleBatch) -> float:
        """One critic step, one actor step, one soft update of both targets; the critic loss."""
        obs, act, next_obs = torch.tensor(b.obs), torch.tensor(b.action), torch.tensor(b.next_obs)
        rew, done = torch.tensor(b.reward).unsqueeze(1), torch.tensor(b.terminated).float().unsqueeze(1)
        with torch.no_grad():
            next_q = self.critic_target(torch.cat([next_obs, self.actor_target(next_obs)], 1))
            y = rew + self.gamma * (1 - done) * next_q
        critic_loss = nn.functional.mse_loss(self.critic(torch.cat([obs, act], 1)), y)
        self.critic_opt.zero_grad()
        critic_loss.backward()
        self.critic_opt.step()
        actor_loss = -self.critic(torch.cat([obs, self.actor(obs)], 1)).mean()
        self.actor_opt.zero_grad()
        actor_loss.backward()
        self.actor_opt.step()
        with torch.no_grad():
            for net, target in ((self.actor, self.actor_target), (self.critic, self.critic_target)):
                for p, tp in zip(net.parameters(), target.parameters(), strict=True):
                    tp.mul_(1 - self.tau).add_(self.tau * p)
        return critic_loss.item()
