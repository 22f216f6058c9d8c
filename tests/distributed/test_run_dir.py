"""A new run never takes over an earlier run's folder: its replay and checkpoint are only for --resume."""

from __future__ import annotations

from pathlib import Path

import pytest

from deploy.cli import main
from deploy.config_loader import load_config
from distributed.run import Trainer
from distributed.run_checkpoint import held_run


@pytest.mark.parametrize(
    ("made", "what"),
    [("checkpoint/meta.json", "a checkpoint"), (".checkpoint.old/meta.json", "a checkpoint"),
     ("replay/shard-0/segment-000001.trb", "replay segments")],
)  # fmt: skip
def test_a_fresh_run_refuses_a_folder_that_holds_a_run(tmp_path: Path, made: str, what: str) -> None:
    (tmp_path / made).parent.mkdir(parents=True)
    (tmp_path / made).write_bytes(b"x")
    assert held_run(tmp_path) == what
    with pytest.raises(ValueError, match=f"already holds a run \\({what}\\).*--resume"):
        Trainer(load_config("pendulum", []), tmp_path)
    assert not (tmp_path / "config.json").exists()  # nothing was written into it


def test_an_empty_or_new_folder_is_fine(tmp_path: Path) -> None:
    (tmp_path / "replay" / "shard-0").mkdir(parents=True)  # a run that never inserted anything
    assert held_run(tmp_path) is None and held_run(tmp_path / "new") is None
    Trainer(load_config("pendulum", []), tmp_path / "new")
    assert (tmp_path / "new" / "config.json").exists()


def test_the_cli_names_the_folder_and_the_way_out(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    (tmp_path / "checkpoint").mkdir()
    assert main(["train", "--config", "pendulum", "--run-dir", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(tmp_path) in err and "--resume" in err
