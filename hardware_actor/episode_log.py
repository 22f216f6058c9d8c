"""The rig's episode log (``episodes.jsonl``): one JSON row per real episode, with the episode number and
the real transitions flown so far, counted on across restarts (a resumed run continues its curve)."""

from __future__ import annotations

import json
import os
import time
from dataclasses import asdict
from pathlib import Path
from types import TracebackType
from typing import Any

from hardware_actor.actor import EpisodeReport


class EpisodeLog:
    """Appends rows to ``path``; on open it continues the counts of the rows already there and cuts off
    a torn last row (a crash mid-write), reported in ``recovered_torn_bytes``. Raises ``ValueError``
    naming the file and line if a complete row is not a log row."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.episodes, self.steps, self.recovered_torn_bytes = 0, 0, 0
        if path.exists():
            data = path.read_bytes()
            complete = data[: data.rfind(b"\n") + 1]
            self.recovered_torn_bytes = len(data) - len(complete)
            if self.recovered_torn_bytes:
                os.truncate(path, len(complete))
            for n, line in enumerate(complete.decode().splitlines(), 1):
                try:
                    row = json.loads(line)
                    self.episodes, self.steps = int(row["episode"]), int(row["real_steps"])
                except (json.JSONDecodeError, KeyError, TypeError, ValueError) as e:
                    raise ValueError(f"{path}, line {n}: not an episode log row ({e})") from None
        path.parent.mkdir(parents=True, exist_ok=True)
        self._file = path.open("a")

    def append(self, report: EpisodeReport) -> dict[str, Any]:
        """Write (and flush) the row of one more episode; returns it."""
        self.episodes, self.steps = self.episodes + 1, self.steps + report.steps
        row = {"t": time.time(), "episode": self.episodes, "real_steps": self.steps, **asdict(report)}
        self._file.write(json.dumps(row) + "\n")
        self._file.flush()
        return row

    def close(self) -> None:
        """Close the file."""
        self._file.close()

    def __enter__(self) -> EpisodeLog:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
