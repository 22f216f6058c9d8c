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
    v_min, v_max = atoms[0], atoms[-1]
    step = (v_max - v_min) / (atoms.numel() - 1)
    shifted = (reward[:, None] + bootstrap[:, None] * atoms[None, :]).clamp(v_min, v_max)
    position = (shifted - v_min) / step  # in [0, N-1]
    below = position.floor().clamp(max=atoms.numel() - 1)
    upper_share = position - below  # 0 where the atom lands exactly on one
    out = torch.zeros_like(probs)
    out.scatter_add_(1, below.long(), probs * (1 - upper_share))
    out.scatter_add_(1, (below + 1).clamp(max=atoms.numel() - 1).long(), probs * upper_share)
    return out


def cross_entropy(target: torch.Tensor, logits: torch.Tensor) -> torch.Tensor:
    """``-sum_i target_i log softmax(logits)_i`` per row: the C51 critic's loss."""
    return -(target * torch.log_softmax(logits, dim=-1)).sum(-1)
