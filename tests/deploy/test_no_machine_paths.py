"""Nothing shipped names a folder of the machine it was made on (``/work/...``, ``/home/...``, ...).

Scans every tracked text file under ``deploy/`` and ``envs/ship/suites/``: checkpoints' ``meta.json`` and
``config.yaml``, configs, READMEs, the studies' logs.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ("deploy", "envs/ship/suites")
MACHINE_PATH = re.compile(r"(?<![\w.~-])/(?:work|home|root|tmp|Users)/")


def machine_paths(file: Path) -> list[str]:
    """``"FILE:LINE: text"`` for each line of a text file that holds an absolute machine path."""
    data = file.read_bytes()
    if b"\0" in data:  # a checkpoint or a figure
        return []
    lines = data.decode("utf-8", errors="replace").splitlines()
    return [f"{file}:{n}: {line.strip()}" for n, line in enumerate(lines, 1) if MACHINE_PATH.search(line)]


def test_no_shipped_file_holds_an_absolute_machine_path() -> None:
    tracked = subprocess.run(
        ["git", "ls-files", "-z", *SHIPPED], cwd=ROOT, capture_output=True, check=True
    ).stdout.split(b"\0")
    files = [ROOT / name.decode() for name in tracked if name]
    assert len(files) > 100  # the checkpoints, configs and logs are all there
    found = [hit for file in files for hit in machine_paths(file)]
    assert not found, "absolute machine paths:\n" + "\n".join(found)


def test_a_trained_on_path_is_named_with_its_file_and_line(tmp_path: Path) -> None:
    meta = tmp_path / "meta.json"
    meta.write_text('{\n  "demos": [\n   "/work/main/runs/demos/climb20_pd2"\n  ]\n}\n')
    assert machine_paths(meta) == [f'{meta}:3: "/work/main/runs/demos/climb20_pd2"']
    relative = tmp_path / "config.yaml"
    relative.write_text("demos: [runs/demos/climb20_pd2]\nout: runs/tmp/x  # a/tmp/ inside a path is fine\n")
    assert machine_paths(relative) == []
