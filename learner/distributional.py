"""The categorical (C51) critic's target (Bellemare et al. 2017): the bootstrapped return distribution
projected back onto the fixed atoms."""

from __future__ import annotations

import torch


def project(
    probs: torch.Tensor, reward: torch.Tensor, bootstrap: torch.Tensor, atoms: torch.Tensor
) -> torch.Tensor:
    """The distribution of ``reward + bootstrap * Z`` (``Z`` on ``atoms`` with ``probs``), on ``atoms``.

    ``probs`` is ``(B, N)``, ``reward`` and ``bootstrap`` (the discount, 0 where the episode terminated)
    ``(B,)``, ``atoms`` ``(N,)`` evenly spaced. Each shifted atom is clipped to the support and its mass
    split between its two neighbours by distance (all of it to one atom it lands on exactly).
    """
    n = atoms.numel()
    step = (atoms[-1] - atoms[0]) / (n - 1)
    shifted = reward[:, None] + bootstrap[:, None] * atoms[None, :]
    position = ((shifted - atoms[0]) / step).clamp(0, n - 1)  # on the support, in atom steps
    below, above = position.floor(), position.ceil()  # one atom where it lands exactly on one
    above_share = position - below
    out = torch.zeros_like(probs)
    out.scatter_add_(1, below.long(), probs * (1 - above_share))
    out.scatter_add_(1, above.long(), probs * above_share)
    return out


def cross_entropy(target: torch.Tensor, logits: torch.Tensor) -> torch.Tensor:
    """``-sum_i target_i log softmax(logits)_i`` per row of ``(B, N)``: the C51 critic's loss."""
    return -(target * torch.log_softmax(logits, dim=1)).sum(1)
