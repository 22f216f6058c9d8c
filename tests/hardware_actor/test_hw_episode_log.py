"""The rig's episode log: rows counted on across a restart, a torn last row cut off, a bad row named."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hardware_actor.actor import EpisodeReport
from hardware_actor.episode_log import EpisodeLog


def _report(steps: int, reward: float = 1.0) -> EpisodeReport:
    return EpisodeReport(steps, reward, True, "tilt", 0.0, 3)


def _rows(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_a_reopened_log_counts_episodes_and_real_transitions_on(tmp_path: Path) -> None:
    path = tmp_path / "spool" / "episodes.jsonl"
    with EpisodeLog(path) as log:
        log.append(_report(5))
        log.append(_report(7, reward=2.5))
    with EpisodeLog(path) as log:  # a resumed run
        assert (log.episodes, log.steps) == (2, 12)
        log.append(_report(3))
    rows = _rows(path)
    assert [(r["episode"], r["real_steps"]) for r in rows] == [(1, 5), (2, 12), (3, 15)]
    assert rows[1]["reward"] == 2.5 and rows[1]["safety"] == "tilt" and rows[1]["policy_version"] == 3


def test_a_torn_last_row_is_cut_off_and_the_counts_come_from_the_last_whole_one(tmp_path: Path) -> None:
    path = tmp_path / "episodes.jsonl"
    with EpisodeLog(path) as log:
        log.append(_report(4))
    with path.open("a") as f:
        f.write('{"t": 1.0, "episode": 2, "real_st')  # power cut mid-write
    with EpisodeLog(path) as log:
        assert log.recovered_torn_bytes == len('{"t": 1.0, "episode": 2, "real_st')
        assert (log.episodes, log.steps) == (1, 4)
        log.append(_report(6))
    assert [(r["episode"], r["real_steps"]) for r in _rows(path)] == [(1, 4), (2, 10)]


def test_a_row_that_is_not_a_log_row_is_named_and_nothing_is_written(tmp_path: Path) -> None:
    path = tmp_path / "episodes.jsonl"
    path.write_text('{"episode": 1, "real_steps": 4}\n{"episode": 2}\n')
    with pytest.raises(ValueError, match=r"episodes\.jsonl, line 2: not an episode log row"):
        EpisodeLog(path)
    assert path.read_text() == '{"episode": 1, "real_steps": 4}\n{"episode": 2}\n'
