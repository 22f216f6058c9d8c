"""The compute ceiling of one DDPG update: its matmuls timed alone at their shapes on this CPU."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise

import torch


@dataclass(frozen=True)
class Matmul:
    """``count`` products of an ``(m, k)`` by a ``(k, n)`` matrix in one update."""

    m: int
    k: int
    n: int
    count: int

    @property
    def flops(self) -> int:
        """Multiply-adds counted as two FLOPs."""
        return 2 * self.m * self.k * self.n * self.count


def _layers(widths: Sequence[int]) -> list[tuple[int, int]]:
    return list(pairwise(widths))


def _passes(layers: list[tuple[int, int]], batch: int, forward: int, backward: int) -> list[Matmul]:
    """A linear layer's forward ``x W`` and, per backward pass, ``dy W^T`` (input grad) and ``x^T dy``."""
    out = []
    for i, o in layers:
        out.append(Matmul(batch, i, o, forward))
        if backward:
            out += [Matmul(batch, o, i, backward), Matmul(i, batch, o, backward)]
    return out


def ddpg_update_matmuls(obs_dim: int, act_dim: int, hidden: Sequence[int], batch: int) -> list[Matmul]:
    """The matmuls of one DDPG update with the action at the critic's input (``critic_action_layer=0``).

    Actor: target forward, online forward + backward. Critic: target forward, online forward + backward
    (critic step), forward + backward again through the actor's loss.
    """
    actor = _layers([obs_dim, *hidden, act_dim])
    critic = _layers([obs_dim + act_dim, *hidden, 1])
    return _passes(actor, batch, forward=2, backward=1) + _passes(critic, batch, forward=3, backward=2)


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
    seconds = sum(mm.count * _seconds_per_matmul(mm, reps) for mm in matmuls)
    flops = sum(mm.flops for mm in matmuls)
    return Ceiling(flops, flops / seconds / 1e9)
