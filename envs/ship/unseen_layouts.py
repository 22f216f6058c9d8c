"""Dock layouts unlike the training generator's (:mod:`envs.ship.layouts`), for testing only.

No ``LayoutKind`` names them, so training never draws them. Each kind takes the ship where the training
layouts never do, in the same local frame (start at the origin heading north, along +x):

- ``narrow``: a straight channel 200-300 m wide (training channels: 300-800 m), the start within 10 % of
  the half-width of the centre line and within 5 deg of its axis;
- ``bend``: a channel 300-600 m wide that turns 15-30 deg to either side 1.5 km in;
- ``stubs``: a channel 500-800 m wide with 3 jetties, alternately from either wall, each reaching a quarter
  to 45 % across, so the ship must weave;
- ``gap``: a breakwater across the course 1.2-2 km ahead, 6 km long, with one opening 300-500 m wide.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from envs.ship.config import ObstacleConfig
from envs.ship.layouts import Generator, Layouts, channel_walls, mix

Array = NDArray[np.float64]
_X0, _BEND_X, _LENGTH = -500.0, 1500.0, 4000.0  # channel start, bend and length (m)


def _start(n: int, rng: np.random.Generator, half: Array, heading_deg: float) -> Array:
    """Starts near the centre line (within 10 % of ``half``), heading within ``heading_deg`` of north."""
    heading = np.radians(rng.uniform(-heading_deg, heading_deg, n))
    return np.stack([np.zeros(n), rng.uniform(-0.1, 0.1, n) * half, heading], -1)


def narrow(n: int, rng: np.random.Generator, cfg: ObstacleConfig) -> Layouts:
    """A straight channel 200-300 m wide, 4 km long."""
    half = rng.uniform(100, 150, n)
    segments = channel_walls(half, _X0, _X0 + _LENGTH)
    target = np.stack([np.full(n, _X0 + _LENGTH - 500), np.zeros(n)], -1)
    return Layouts(segments, np.ones(segments.shape[:2], bool), _start(n, rng, half, 5.0), target)


def bend(n: int, rng: np.random.Generator, cfg: ObstacleConfig) -> Layouts:
    """A channel 300-600 m wide turning by 15-30 deg to either side at x = 1.5 km, 2.5 km on after it."""
    half = rng.uniform(150, 300, n)
    beta = np.radians(rng.uniform(15, 30, n)) * rng.choice([-1.0, 1.0], n)
    d2 = np.stack([np.cos(beta), np.sin(beta)], -1)  # the second leg's direction
    n1, n2 = np.array([0.0, 1.0]), np.stack([-np.sin(beta), np.cos(beta)], -1)
    corner, end = np.array([_BEND_X, 0.0]), np.array([_BEND_X, 0.0]) + 2500.0 * d2
    segments = []
    for s in (-1.0, 1.0):
        knee = corner + s * half[:, None] * (n1 + n2) / (1 + np.cos(beta))[:, None]  # the offset lines meet
        first = np.concatenate([np.stack([np.full(n, _X0), s * half], -1), knee], -1)
        second = np.concatenate([knee, end + s * half[:, None] * n2], -1)
        segments += [first, second]
    target = corner + 2000.0 * d2
    return Layouts(np.stack(segments, 1), np.ones((n, 4), bool), _start(n, rng, half, 10.0), target)


def stubs(n: int, rng: np.random.Generator, cfg: ObstacleConfig) -> Layouts:
    """A channel 500-800 m wide with 3 jetties 600-900 m apart, alternately from either wall, each
    reaching 25-45 % of the width into it."""
    half = rng.uniform(250, 400, n)
    first_side = rng.choice([-1.0, 1.0], n)
    x = 400.0 + np.cumsum(rng.uniform(600, 900, (n, 3)), axis=1)  # 1.0-1.3 km, then every 0.6-0.9 km
    side = first_side[:, None] * np.array([1.0, -1.0, 1.0])
    reach = rng.uniform(0.25, 0.45, (n, 3)) * 2 * half[:, None]
    wall_y = side * half[:, None]
    jetties = np.stack([x, wall_y, x, wall_y - side * reach], -1)
    segments = np.concatenate([channel_walls(half, _X0, _X0 + _LENGTH), jetties], 1)
    target = np.stack([np.full(n, _X0 + _LENGTH - 500), np.zeros(n)], -1)
    return Layouts(segments, np.ones(segments.shape[:2], bool), _start(n, rng, half, 10.0), target)


def gap(n: int, rng: np.random.Generator, cfg: ObstacleConfig) -> Layouts:
    """A breakwater across the course 1.2-2 km ahead, from y = -3 to +3 km, with one opening 300-500 m
    wide centred within 400 m of the course line."""
    wall_x, width, centre = rng.uniform(1200, 2000, n), rng.uniform(300, 500, n), rng.uniform(-400, 400, n)
    left = np.stack([wall_x, np.full(n, -3000.0), wall_x, centre - width / 2], -1)
    right = np.stack([wall_x, centre + width / 2, wall_x, np.full(n, 3000.0)], -1)
    start = np.stack([np.zeros(n), np.zeros(n), np.radians(rng.uniform(-20, 20, n))], -1)
    target = np.stack([wall_x + 1500, centre], -1)
    return Layouts(np.stack([left, right], 1), np.ones((n, 2), bool), start, target)


UNSEEN: dict[str, Generator] = {"narrow": narrow, "bend": bend, "stubs": stubs, "gap": gap}


def generate_unseen(n: int, rng: np.random.Generator) -> Layouts:
    """``n`` layouts of the four unseen kinds drawn uniformly, rotated and shifted as training's are."""
    return mix(n, rng, ObstacleConfig(), list(UNSEEN.values()))
