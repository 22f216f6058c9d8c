"""Nested mappings as configs hold them (YAML trees, ``model_dump()`` output): one laid over another."""

from __future__ import annotations

from typing import Any


def merge_trees(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    """``override`` laid over ``base``: mappings merge key by key; a list, a scalar or ``None`` replaces.
    Neither argument is changed."""
    merged = dict(base)
    for key, value in override.items():
        below = merged.get(key)
        merged[key] = (
            merge_trees(below, value) if isinstance(below, dict) and isinstance(value, dict) else value
        )
    return merged
