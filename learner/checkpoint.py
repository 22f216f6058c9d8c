"""Atomic on-disk checkpoints: tensors via ``torch.save`` (loaded with ``weights_only=True``) + JSON."""

from __future__ import annotations

import json
import logging
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import torch

log = logging.getLogger(__name__)


class CheckpointError(RuntimeError):
    """A checkpoint is missing, truncated or corrupt; the message names the file."""


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def save_checkpoint(directory: Path, tensors: dict[str, Any], meta: dict[str, Any]) -> None:
    """Write ``tensors`` (nested dicts of tensors/ints) and ``meta`` (JSON) to ``directory`` atomically.

    The new checkpoint is built in a sibling temp folder, fsynced, then swapped in by rename, so a
    crash at any point leaves either the old or the new checkpoint complete, never a mix.
    """
    directory = Path(directory)
    directory.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{directory.name}.tmp-", dir=directory.parent))
    for name, obj in tensors.items():
        with open(tmp / f"{name}.pt", "wb") as f:
            torch.save(obj, f)
            f.flush()
            os.fsync(f.fileno())
    with open(tmp / "meta.json", "w") as f:
        json.dump(meta, f, indent=1, sort_keys=True)
        f.flush()
        os.fsync(f.fileno())
    old = directory.with_name(f".{directory.name}.old")
    if old.exists():
        shutil.rmtree(old)
    if directory.exists():
        os.replace(directory, old)
    os.replace(tmp, directory)
    _fsync_dir(directory.parent)
    shutil.rmtree(old, ignore_errors=True)


def load_checkpoint(directory: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """Return ``(tensors, meta)`` from ``directory``; never unpickles arbitrary objects.

    A save that crashed between its two renames leaves no ``directory`` but the complete previous one as
    ``.NAME.old`` beside it: that one is loaded (and logged). Raises :class:`CheckpointError` naming the
    file that is missing or corrupt.
    """
    directory = Path(directory)
    old = directory.with_name(f".{directory.name}.old")
    if not directory.exists() and (old / "meta.json").is_file():
        log.warning("%s is missing (a save crashed mid-swap): loading the previous one, %s", directory, old)
        directory = old
    meta_path = directory / "meta.json"
    if not meta_path.is_file():
        raise CheckpointError(f"{meta_path}: no checkpoint here (meta.json missing)")
    try:
        meta = json.loads(meta_path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise CheckpointError(f"{meta_path}: corrupt JSON ({e})") from e
    tensors: dict[str, Any] = {}
    for path in sorted(directory.glob("*.pt")):
        try:
            tensors[path.stem] = torch.load(path, map_location="cpu", weights_only=True)
        except Exception as e:  # torch raises several types for truncated/corrupt/unsafe files
            raise CheckpointError(f"{path}: cannot load checkpoint tensors ({type(e).__name__}: {e})") from e
    return tensors, meta
