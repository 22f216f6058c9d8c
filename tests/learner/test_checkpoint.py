"""Atomic checkpoints: a crash at any point of a save leaves the newest complete checkpoint loadable."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import torch

from learner.checkpoint import CheckpointError, load_checkpoint, save_checkpoint

ROOT = Path(__file__).resolve().parents[2]

CRASH = textwrap.dedent(
    """
    import os, sys, torch
    sys.path.insert(0, {root!r})
    from learner.checkpoint import save_checkpoint
    calls, real = [], os.replace
    def replace(src, dst):
        calls.append(dst)
        if len(calls) == {crash_at}:
            os._exit(3)  # the process dies here: power cut, OOM kill
        real(src, dst)
    os.replace = replace
    save_checkpoint({path!r}, {{"learner": {{"w": torch.full((3,), 2.0)}}}}, {{"version": 2}})
    """
)


def _crash_save(path: Path, crash_at: int) -> None:
    code = CRASH.format(root=str(ROOT), path=str(path), crash_at=crash_at)
    assert subprocess.run([sys.executable, "-c", code], timeout=120).returncode == 3


def test_a_round_trip_keeps_tensors_and_meta(tmp_path: Path) -> None:
    save_checkpoint(tmp_path / "ckpt", {"learner": {"w": torch.arange(4.0), "step": 7}}, {"version": 1})
    tensors, meta = load_checkpoint(tmp_path / "ckpt")
    assert meta == {"version": 1} and tensors["learner"]["step"] == 7
    assert torch.equal(tensors["learner"]["w"], torch.arange(4.0))


@pytest.mark.parametrize(("crash_at", "version"), [(1, 1), (2, 1)])
def test_a_save_killed_at_either_rename_leaves_a_loadable_checkpoint(
    tmp_path: Path, crash_at: int, version: int
) -> None:
    """Killed before the old one moves aside (1) or between the two renames (2, the folder is gone then):
    the previous checkpoint loads, whole."""
    path = tmp_path / "checkpoint"
    save_checkpoint(path, {"learner": {"w": torch.full((3,), 1.0)}}, {"version": 1})
    _crash_save(path, crash_at)
    assert path.exists() == (crash_at == 1)
    tensors, meta = load_checkpoint(path)
    assert meta["version"] == version and torch.equal(tensors["learner"]["w"], torch.full((3,), 1.0))


def test_the_next_save_after_a_crash_replaces_the_fallback(tmp_path: Path) -> None:
    path = tmp_path / "checkpoint"
    save_checkpoint(path, {"learner": {"w": torch.zeros(2)}}, {"version": 1})
    _crash_save(path, 2)
    save_checkpoint(path, {"learner": {"w": torch.ones(2)}}, {"version": 3})
    _, meta = load_checkpoint(path)
    assert meta["version"] == 3 and not path.with_name(".checkpoint.old").exists()


def test_a_corrupt_tensor_file_is_named(tmp_path: Path) -> None:
    save_checkpoint(tmp_path / "ckpt", {"learner": {"w": torch.zeros(2)}}, {"version": 1})
    (tmp_path / "ckpt" / "learner.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError, match=r"learner\.pt"):
        load_checkpoint(tmp_path / "ckpt")
    with pytest.raises(CheckpointError, match=r"meta\.json missing"):
        load_checkpoint(tmp_path / "nothing-here")
