"""Wireframe geometry (numpy polylines) for the scenes: circles, hemispheres, cylinders, cones."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def circle(center: Array, radius: float, n: int = 48) -> Array:
    """Closed horizontal circle ``(n + 1, len(center))`` (3-D: in the plane z = center z)."""
    t = np.linspace(0.0, 2 * np.pi, n + 1)
    pts = np.tile(np.asarray(center, dtype=np.float64), (n + 1, 1))
    pts[:, 0] += radius * np.cos(t)
    pts[:, 1] += radius * np.sin(t)
    return pts


def hemisphere(center: Array, radius: float, rings: int = 4, meridians: int = 8) -> list[Array]:
    """Lower hemisphere (below ``center``): horizontal rings and meridian arcs."""
    c = np.asarray(center, dtype=np.float64)
    strips = []
    for lat in np.linspace(0.0, np.pi / 2, rings, endpoint=False):
        ring = circle(c - [0.0, 0.0, radius * np.sin(lat)], radius * np.cos(lat))
        strips.append(ring)
    down = np.linspace(0.0, np.pi / 2, 16)
    for lon in np.linspace(0.0, 2 * np.pi, meridians, endpoint=False):
        r = radius * np.cos(down)
        strips.append(c + np.stack([r * np.cos(lon), r * np.sin(lon), -radius * np.sin(down)], -1))
    return strips


def cylinder(axis_xy: Array, radius: float, z0: float, z1: float, lines: int = 8) -> list[Array]:
    """Vertical cylinder about ``axis_xy`` from ``z0`` to ``z1``: two rings and vertical lines."""
    x, y = axis_xy
    strips = [circle(np.array([x, y, z0]), radius), circle(np.array([x, y, z1]), radius)]
    for t in np.linspace(0.0, 2 * np.pi, lines, endpoint=False):
        px, py = x + radius * np.cos(t), y + radius * np.sin(t)
        strips.append(np.array([[px, py, z0], [px, py, z1]]))
    return strips


def cone(apex: Array, half_angle_rad: float, depth: float, lines: int = 8) -> list[Array]:
    """Downward cone with its apex at ``apex``, cut at ``depth`` below it: rim, mid ring, generators."""
    a = np.asarray(apex, dtype=np.float64)
    rim_r = depth * np.tan(half_angle_rad)
    strips = [circle(a - [0.0, 0.0, depth], rim_r), circle(a - [0.0, 0.0, depth / 2], rim_r / 2)]
    for t in np.linspace(0.0, 2 * np.pi, lines, endpoint=False):
        strips.append(np.array([a, a + np.array([rim_r * np.cos(t), rim_r * np.sin(t), -depth])]))
    return strips
