"""Batched quaternion helpers, scalar last ``(x, y, z, w)``, component-major arrays ``(4, N)``."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def rotation_matrix(q: Array) -> Array:
    """Rotation matrices ``(3, 3, N)`` (body -> world) of unit quaternions ``(4, N)``."""
    x, y, z, w = q
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    return np.array(
        [
            [1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy)],
            [2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx)],
            [2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy)],
        ]
    )


def multiply(a: Array, b: Array) -> Array:
    """Hamilton product ``a ⊗ b`` of quaternion arrays ``(4, N)``."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )


def conjugate(q: Array) -> Array:
    """Inverse of unit quaternions ``(4, N)``."""
    return q * np.array([-1.0, -1.0, -1.0, 1.0])[:, None]


def from_rotation_vector(rv: Array) -> Array:
    """Exponential map: unit quaternions ``(4, N)`` of rotation vectors ``(3, N)`` (radians)."""
    angle = np.sqrt(np.einsum("in,in->n", rv, rv))
    half = 0.5 * angle
    scale = np.where(angle > 1e-12, np.sin(half) / np.where(angle > 1e-12, angle, 1.0), 0.5)
    return np.concatenate([rv * scale, np.cos(half)[None]])


def to_rotation_vector(q: Array) -> Array:
    """Logarithm map: rotation vectors ``(3, N)`` of unit quaternions ``(4, N)`` (shortest rotation)."""
    q = canonical(q)
    s = np.sqrt(np.einsum("in,in->n", q[:3], q[:3]))
    angle = 2.0 * np.arctan2(s, q[3])
    scale = np.where(s > 1e-12, angle / np.where(s > 1e-12, s, 1.0), 2.0)
    return q[:3] * scale


def canonical(q: Array) -> Array:
    """``q`` with the sign chosen so that ``qw >= 0`` (the observation's convention)."""
    return q * np.where(q[3] < 0.0, -1.0, 1.0)


def tilt_rad(q: Array) -> Array:
    """Angle between body z and world z per quaternion ``(4, N)``; need not be unit (mocap may send so)."""
    x, y = q[0], q[1]
    norm2 = np.maximum(np.einsum("in,in->n", q, q), 1e-24)
    return np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y) / norm2, -1.0, 1.0))


def normalised(q: Array) -> Array:
    """``q`` scaled to unit norm."""
    return q / np.sqrt(np.einsum("in,in->n", q, q))
