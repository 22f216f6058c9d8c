"""A run's checkpoint: every task's learner state (tensors) plus JSON metadata, written atomically."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from learner.checkpoint import CheckpointError, load_checkpoint, save_checkpoint


def save_run_checkpoint(directory: Path, learners: dict[str, dict[str, Any]], meta: dict[str, Any]) -> None:
    """Write ``learners`` (task -> learner state) and ``meta`` to ``directory`` atomically."""
    save_checkpoint(directory, learners, meta)


def load_run_checkpoint(directory: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """Read a run checkpoint; raises :class:`CheckpointError` naming what is missing or corrupt."""
    states, meta = load_checkpoint(directory)
    for key in ("config", "tasks"):
        if key not in meta:
            raise CheckpointError(f"{Path(directory) / 'meta.json'}: missing key {key!r}")
    missing = [t for t in meta["tasks"] if t not in states]
    if missing:
        raise CheckpointError(f"{directory}: no learner state for task(s) {missing}")
    return states, meta
