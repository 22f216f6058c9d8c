"""Batched planar geometry for the ship tasks: body frames, rays and line-segment obstacles.

Coordinates are North-East (x north, y east, metres); a body frame has x forward and y to starboard,
so a body point ``b`` of a ship at ``(x, y)`` with heading ``psi`` is at ``(x, y) + R(psi) b``.
Segments are ``(..., 4)`` arrays ``[x1, y1, x2, y2]``; ``valid`` masks padding rows.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Mask = NDArray[np.bool_]
_EPS = 1e-12


def _cross(ax: Array, ay: Array, bx: Array, by: Array) -> Array:
    """z-component of the 2-D cross product."""
    return ax * by - ay * bx


def body_to_world(pos: Array, psi: Array, body: Array) -> Array:
    """World points ``(N, P, 2)`` of body points ``body (P, 2)`` on ships at ``pos (N, 2)``, ``psi (N,)``."""
    c, s = np.cos(psi)[:, None], np.sin(psi)[:, None]
    bx, by = body[None, :, 0], body[None, :, 1]
    return np.stack([pos[:, :1] + c * bx - s * by, pos[:, 1:] + s * bx + c * by], axis=-1)


def hull_outline(length: float, beam: float) -> Array:
    """Body-frame vertices ``(5, 2)`` of a pointed-bow hull outline (closed implicitly)."""
    half_l, half_b = length / 2, beam / 2
    shoulder = half_l - beam
    return np.array(
        [[-half_l, -half_b], [shoulder, -half_b], [half_l, 0.0], [shoulder, half_b], [-half_l, half_b]]
    )


def ray_distances(origin: Array, angle: Array, segments: Array, valid: Mask, max_range: float) -> Array:
    """Distance along each ray to the nearest segment, capped at ``max_range``.

    ``origin (N, R, 2)`` and ``angle (N, R)`` (rad from north) define the rays; ``segments (N, S, 4)``
    with mask ``valid (N, S)``. Returns ``(N, R)``. Parallel segments are not hit.
    """
    ox, oy = origin[..., 0, None], origin[..., 1, None]
    dx, dy = np.cos(angle)[..., None], np.sin(angle)[..., None]
    px, py = segments[:, None, :, 0], segments[:, None, :, 1]
    ex, ey = segments[:, None, :, 2] - px, segments[:, None, :, 3] - py
    denom = _cross(dx, dy, ex, ey)
    safe = np.where(np.abs(denom) > _EPS, denom, 1.0)
    wx, wy = px - ox, py - oy
    t = _cross(wx, wy, ex, ey) / safe
    s = _cross(wx, wy, dx, dy) / safe
    hit = (np.abs(denom) > _EPS) & (s >= 0) & (s <= 1) & (t >= 0) & valid[:, None, :]
    return np.minimum(np.where(hit, t, np.inf).min(axis=-1, initial=np.inf), max_range)


def point_segment_distance(px: Array, py: Array, seg: Array) -> Array:
    """Distance from points ``(px, py)`` to segments ``seg (..., 4)`` (broadcast)."""
    ax, ay, bx, by = seg[..., 0], seg[..., 1], seg[..., 2], seg[..., 3]
    ex, ey = bx - ax, by - ay
    t = np.clip(((px - ax) * ex + (py - ay) * ey) / np.maximum(ex * ex + ey * ey, _EPS), 0.0, 1.0)
    return np.hypot(px - ax - t * ex, py - ay - t * ey)


def segment_distance(a: Array, b: Array) -> Array:
    """Minimum distance between segments ``a`` and ``b`` (``(..., 4)``, broadcast); 0 where they cross."""
    ex, ey = a[..., 2] - a[..., 0], a[..., 3] - a[..., 1]
    fx, fy = b[..., 2] - b[..., 0], b[..., 3] - b[..., 1]
    wx, wy = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]
    denom = _cross(ex, ey, fx, fy)
    safe = np.where(np.abs(denom) > _EPS, denom, 1.0)
    s, t = _cross(wx, wy, fx, fy) / safe, _cross(wx, wy, ex, ey) / safe
    crosses = (np.abs(denom) > _EPS) & (s >= 0) & (s <= 1) & (t >= 0) & (t <= 1)
    ends = np.minimum(
        np.minimum(
            point_segment_distance(a[..., 0], a[..., 1], b), point_segment_distance(a[..., 2], a[..., 3], b)
        ),
        np.minimum(
            point_segment_distance(b[..., 0], b[..., 1], a), point_segment_distance(b[..., 2], b[..., 3], a)
        ),
    )
    return np.where(crosses, 0.0, ends)


def hull_clearance(pos: Array, psi: Array, outline: Array, segments: Array, valid: Mask) -> Array:
    """Smallest distance ``(N,)`` between each ship's hull outline and its valid segments (inf if none)."""
    corners = body_to_world(pos, psi, outline)
    edges = np.concatenate([corners, np.roll(corners, -1, axis=1)], axis=-1)  # (N, P, 4)
    dist = segment_distance(edges[:, :, None, :], segments[:, None, :, :])
    return np.where(valid[:, None, :], dist, np.inf).min(axis=(1, 2), initial=np.inf)
