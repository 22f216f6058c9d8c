"""The compute ceiling of one DDPG update: its matmuls timed alone at their shapes on this CPU."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise

import torch


@dataclass(frozen=True)
class Matmul:
    """One product of an ``(m, k)`` by a ``(k, n)`` matrix."""

    m: int
    k: int
    n: int

    @property
    def flops(self) -> int:
        """Multiply-adds counted as two FLOPs."""
        return 2 * self.m * self.k * self.n


Layers = list[tuple[int, int]]


def _forward(layers: Layers, batch: int) -> list[Matmul]:
    return [Matmul(batch, i, o) for i, o in layers]


def _input_grads(layers: Layers, batch: int) -> list[Matmul]:
    return [Matmul(batch, o, i) for i, o in layers]  # dy W^T


def _weight_grads(layers: Layers, batch: int) -> list[Matmul]:
    return [Matmul(i, batch, o) for i, o in layers]  # x^T dy


def ddpg_update_matmuls(obs_dim: int, act_dim: int, hidden: Sequence[int], batch: int) -> list[Matmul]:
    """The matmuls one DDPG update needs, the action at the critic's input (``critic_action_layer=0``).

    Targets: one forward pass each. Critic step: forward, weight gradients, input gradients past the first
    layer. Actor step: the actor's forward, weight gradients and inner input gradients; the critic's
    forward and input gradients down to the action (its weights are held fixed). Each backward product
    costs what its forward one does, so a backward pass is about twice a forward one.
    """
    actor = list(pairwise([obs_dim, *hidden, act_dim]))
    critic = list(pairwise([obs_dim + act_dim, *hidden, 1]))
    b = batch
    targets = _forward(actor, b) + _forward(critic, b)
    critic_step = _forward(critic, b) + _weight_grads(critic, b) + _input_grads(critic[1:], b)
    actor_step = (_forward(actor, b) + _weight_grads(actor, b) + _input_grads(actor[1:], b)) + (
        _forward(critic, b) + _input_grads(critic, b)
    )
    return targets + critic_step + actor_step


def _seconds_per_matmul(mm: Matmul, reps: int, rounds: int = 3) -> float:
    a, b = torch.randn(mm.m, mm.k), torch.randn(mm.k, mm.n)
    out = torch.empty(mm.m, mm.n)
    best = float("inf")
    for _ in range(rounds):
        t0 = time.perf_counter()
        for _ in range(reps):
            torch.mm(a, b, out=out)
        best = min(best, (time.perf_counter() - t0) / reps)
    return best


@dataclass(frozen=True)
class Ceiling:
    """Updates/s if an update were nothing but its matmuls, at this CPU's measured rate for each shape."""

    flops_per_update: int
    gflops_per_s: float

    @property
    def updates_per_s(self) -> float:
        """The ceiling itself: ``gflops_per_s`` over the update's FLOPs."""
        return self.gflops_per_s * 1e9 / self.flops_per_update


def compute_ceiling(matmuls: Sequence[Matmul], reps: int) -> Ceiling:
    """Time each matmul ``reps`` times (best of 3 rounds, at the current ``torch`` thread count)."""
    seconds = sum(_seconds_per_matmul(mm, reps) for mm in matmuls)
    flops = sum(mm.flops for mm in matmuls)
    return Ceiling(flops, flops / seconds / 1e9)
