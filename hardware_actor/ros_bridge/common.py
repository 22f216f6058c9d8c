"""Config loading and the message <-> 19-value mapping shared by the bridge and the publisher nodes."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

DEFAULT_CONFIG = Path(__file__).with_name("bridge.yaml")


def load_config(path: str | None, **overrides: Any) -> dict[str, Any]:
    """The bridge config (``bridge.yaml`` by default) with non-None ``overrides`` applied."""
    with open(path or DEFAULT_CONFIG) as f:
        cfg = yaml.safe_load(f)
    cfg.update({k: v for k, v in overrides.items() if v is not None})
    return cfg


def merge(pose: Any, twist: Any, accel: Any) -> list[float]:
    """The 19 values (position, quaternion xyzw, v, w, a, alpha) from Pose/Twist/AccelStamped messages."""
    p, q = pose.pose.position, pose.pose.orientation
    out = [p.x, p.y, p.z, q.x, q.y, q.z, q.w]
    for msg in (twist.twist, accel.accel):
        out += [msg.linear.x, msg.linear.y, msg.linear.z, msg.angular.x, msg.angular.y, msg.angular.z]
    return out


def split(values: list[float], pose: Any, twist: Any, accel: Any) -> None:
    """Fill the three messages from 19 values (the inverse of :func:`merge`)."""
    p, q = pose.pose.position, pose.pose.orientation
    p.x, p.y, p.z, q.x, q.y, q.z, q.w = values[:7]
    for msg, start in ((twist.twist, 7), (accel.accel, 13)):
        v = values[start : start + 6]
        msg.linear.x, msg.linear.y, msg.linear.z, msg.angular.x, msg.angular.y, msg.angular.z = v
