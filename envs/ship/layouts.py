"""Generated dock layouts (channels, piers, random segments), vectorised over the ships being reset.

Each generator builds ``n`` layouts in a local frame (start near the origin heading north, the target
ahead); :func:`generate` mixes the kinds, pads them to one segment count and rotates and shifts every
layout randomly about the origin so that start heading and position vary.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from envs.ship.config import LayoutKind, ObstacleConfig
from envs.ship.geometry import point_segment_distance

Array = NDArray[np.float64]
_MAX_OFFSET_M = 500.0
_CLEARANCE_M = 300.0  # random segments this close to the start or target are dropped


@dataclass
class Layouts:
    """n layouts: ``segments (n, S, 4)``, ``valid (n, S)``, ``start (n, 3)`` x y psi, ``target (n, 2)``."""

    segments: Array
    valid: NDArray[np.bool_]
    start: Array
    target: Array


def _u(rng: np.random.Generator, lo: float, hi: float, n: int) -> Array:
    return rng.uniform(lo, hi, n)


def channel_walls(half: Array, x0: float, x1: float) -> Array:
    """The two walls ``(n, 2, 4)`` of straight channels of half-widths ``half (n,)`` from ``x0`` to ``x1``."""
    n = len(half)
    return np.stack([np.stack([np.full(n, x0), s * half, np.full(n, x1), s * half], -1) for s in (-1, 1)], 1)


def channel(n: int, rng: np.random.Generator, cfg: ObstacleConfig) -> Layouts:
    """Two parallel walls 300-800 m apart and 4 km long; start at one end, target at the other."""
    half_w, x0, x1 = _u(rng, 150, 400, n), -500.0, 3500.0
    walls = channel_walls(half_w, x0, x1)
    start = np.stack([np.zeros(n), _u(rng, -0.3, 0.3, n) * half_w, np.radians(_u(rng, -15, 15, n))], -1)
    target = np.stack([np.full(n, x1 - 500), np.zeros(n)], -1)
    return Layouts(walls, np.ones(walls.shape[:2], bool), start, target)


def piers(n: int, rng: np.random.Generator, cfg: ObstacleConfig) -> Layouts:
    """A quay 1.5-2.5 km ahead with 3-5 perpendicular piers (2-4 slots); target: the middle of a slot."""
    slots = rng.integers(2, 5, n)
    gap, length, quay_x = _u(rng, 250, 450, n), _u(rng, 300, 600, n), _u(rng, 1500, 2500, n)
    half = slots * gap / 2
    j = np.arange(5)[None, :]
    pier_y = -half[:, None] + j * gap[:, None]
    tip_x, quay_col = (quay_x - length)[:, None], quay_x[:, None]
    pier = np.stack([np.broadcast_to(c, pier_y.shape) for c in (tip_x, pier_y, quay_col, pier_y)], -1)
    quay = np.stack([quay_x, -half, quay_x, half], -1)[:, None]
    segments = np.concatenate([quay, pier], axis=1)
    valid = np.concatenate([np.ones((n, 1), bool), j <= slots[:, None]], axis=1)
    slot = rng.integers(0, slots)
    target = np.stack([quay_x - length / 2, -half + (slot + 0.5) * gap], -1)
    start = np.stack([np.zeros(n), _u(rng, -500, 500, n), np.radians(_u(rng, -30, 30, n))], -1)
    return Layouts(segments, valid, start, target)


def random_segments(n: int, rng: np.random.Generator, cfg: ObstacleConfig) -> Layouts:
    """``cfg.random_segments`` segments of 100-600 m scattered between start and a target 3 km ahead."""
    m = cfg.random_segments
    cx, cy = rng.uniform(0, 3000, (n, m)), rng.uniform(-1500, 1500, (n, m))
    half, ang = rng.uniform(50, 300, (n, m)), rng.uniform(-np.pi, np.pi, (n, m))
    dx, dy = half * np.cos(ang), half * np.sin(ang)
    segments = np.stack([cx - dx, cy - dy, cx + dx, cy + dy], -1)
    start = np.stack([np.zeros(n), np.zeros(n), np.radians(_u(rng, -30, 30, n))], -1)
    target = np.stack([np.full(n, 3000.0), _u(rng, -1000, 1000, n)], -1)
    clear = np.minimum(
        point_segment_distance(start[:, :1], start[:, 1:2], segments),
        point_segment_distance(target[:, :1], target[:, 1:], segments),
    )
    return Layouts(segments, clear > _CLEARANCE_M, start, target)


Generator = Callable[[int, np.random.Generator, ObstacleConfig], Layouts]

GENERATORS: dict[str, Generator] = {
    "channel": channel,
    "piers": piers,
    "random": random_segments,
}


def _rotate(xy: Array, c: Array, s: Array, shift: Array) -> Array:
    """Rotate points ``(..., 2)`` by per-layout ``(c, s)`` (broadcast over the leading axis) and shift."""
    x, y = xy[..., 0], xy[..., 1]
    return np.stack([c * x - s * y, s * x + c * y], -1) + shift


def generate(n: int, rng: np.random.Generator, cfg: ObstacleConfig) -> Layouts:
    """``n`` layouts of kinds drawn uniformly from ``cfg.layouts``, randomly rotated and shifted."""
    layouts: list[LayoutKind] = list(cfg.layouts)
    return mix(n, rng, cfg, [GENERATORS[kind] for kind in layouts])


def mix(n: int, rng: np.random.Generator, cfg: ObstacleConfig, kinds: Sequence[Generator]) -> Layouts:
    """``n`` layouts of ``kinds`` drawn uniformly, padded to one segment count, rotated and shifted
    randomly about the origin."""
    pick = rng.integers(0, len(kinds), n)
    parts = {k: make(int((pick == k).sum()), rng, cfg) for k, make in enumerate(kinds)}
    width = max(p.segments.shape[1] for p in parts.values())
    out = Layouts(np.zeros((n, width, 4)), np.zeros((n, width), bool), np.zeros((n, 3)), np.zeros((n, 2)))
    for k, part in parts.items():
        rows, s = pick == k, part.segments.shape[1]
        out.segments[rows, :s], out.valid[rows, :s] = part.segments, part.valid
        out.start[rows], out.target[rows] = part.start, part.target
    theta = rng.uniform(-np.pi, np.pi, n)
    c, s = np.cos(theta), np.sin(theta)
    shift = rng.uniform(-_MAX_OFFSET_M, _MAX_OFFSET_M, (n, 2))
    ends = out.segments.reshape(n, width, 2, 2)
    out.segments = _rotate(ends, c[:, None, None], s[:, None, None], shift[:, None, None]).reshape(
        n, width, 4
    )
    out.target = _rotate(out.target, c, s, shift)
    out.start[:, :2] = _rotate(out.start[:, :2], c, s, shift)
    out.start[:, 2] = out.start[:, 2] + theta
    return out
