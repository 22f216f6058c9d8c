"""The segment log on its own: numbering and rotation, unbuffered appends, fsync by interval, replay order,
skip-and-count of damage, pruning and the pruned-row counts it keeps."""

from __future__ import annotations

import logging
import os
from pathlib import Path
from types import SimpleNamespace

import pytest

from distributed import persistence
from distributed.persistence import SegmentLog, encode_record
from learner import records
from tests.distributed.helpers import make_batch

SIM = ("mav", "sim")


def _log(path: Path, segment_rows: int = 4, interval_s: float = 1e9) -> SegmentLog:
    return SegmentLog(path, segment_rows=segment_rows, interval_s=interval_s)


def _names(path: Path) -> list[str]:
    return sorted(p.name for p in path.glob("segment-*"))


def _rows_per_file(path: Path) -> list[int]:
    return [sum(len(r.batch) for r in records.scan(p.read_bytes())) for p in sorted(path.glob("segment-*"))]


def _replayed(log: SegmentLog) -> list[tuple[str, str, list[int], str | None]]:
    return [(t, b.source, b.reward.astype(int).tolist(), k) for t, b, k in log.replay()]


def test_segments_are_numbered_from_one_and_rotate_after_segment_rows(tmp_path):
    log = _log(tmp_path / "new" / "dir")
    for i in range(9):
        log.append("mav", make_batch(1, start=i))
    assert _names(tmp_path / "new" / "dir") == [
        "segment-000001.trb",
        "segment-000002.trb",
        "segment-000003.trb",
    ]
    assert _rows_per_file(tmp_path / "new" / "dir") == [4, 4, 1]


def test_a_batch_that_fills_a_segment_closes_it(tmp_path):
    log = _log(tmp_path)
    log.append("mav", make_batch(4))
    log.append("mav", make_batch(4, start=4))
    assert _rows_per_file(tmp_path) == [4, 4]


def test_an_append_is_on_disk_before_any_sync_or_close(tmp_path):
    log = _log(tmp_path)
    log.append("mav", make_batch(2), "a:0")
    assert _replayed(_log(tmp_path)) == [("mav", "sim", [0, 1], "a:0")]


def test_a_reopened_log_replays_oldest_first_and_writes_a_new_segment(tmp_path):
    log = _log(tmp_path)
    for i in range(3):
        log.append(
            "mav" if i != 1 else "ship", make_batch(4, start=4 * i, source="real"), f"r:{i}" if i else None
        )
    log.close()
    log.close()  # closing twice is harmless
    again = _log(tmp_path)
    assert _replayed(again) == [
        ("mav", "real", [0, 1, 2, 3], None),
        ("ship", "real", [4, 5, 6, 7], "r:1"),
        ("mav", "real", [8, 9, 10, 11], "r:2"),
    ]
    third = (tmp_path / "segment-000003.trb").read_bytes()
    again.append("mav", make_batch(1, start=12))
    assert _names(tmp_path)[-1] == "segment-000004.trb"
    assert (tmp_path / "segment-000003.trb").read_bytes() == third


def test_an_append_after_close_starts_a_new_segment(tmp_path):
    log = _log(tmp_path)
    log.append("mav", make_batch(1))
    log.close()
    log.append("mav", make_batch(1, start=1))
    assert _rows_per_file(tmp_path) == [1, 1]


def test_a_file_that_is_not_a_segment_name_is_ignored_not_read(tmp_path, caplog):
    log = _log(tmp_path)
    log.append("mav", make_batch(4))
    log.append("mav", make_batch(4, start=4))
    (tmp_path / "segment-0.trb").write_bytes(encode_record("mav", make_batch(1, start=99)))  # sorts first
    again = _log(tmp_path)
    with caplog.at_level(logging.WARNING, logger="distributed.persistence"):
        assert [r for _, _, r, _ in _replayed(again)] == [[0, 1, 2, 3], [4, 5, 6, 7]]
    assert again.stray_files == ["segment-0.trb"]
    assert f"replay log {tmp_path}: ignoring segment-0.trb" in caplog.records[0].getMessage()


def test_every_damaged_record_is_counted_and_everything_intact_after_it_kept(tmp_path, caplog):
    good = [encode_record("mav", make_batch(2, start=2 * k)) for k in range(3)]
    flipped = bytearray(good[1])
    flipped[-1] ^= 0xFF
    task_7 = records.encode(make_batch(1, start=50), {"task": 7})  # intact, but not a replay record
    key_3 = records.encode(make_batch(1, start=51), {"task": "mav", "key": 3})
    parts = [good[0], bytes(flipped), task_7, key_3, good[2], b"TRB1torn"]
    seg = tmp_path / "segment-000001.trb"
    seg.write_bytes(b"".join(parts))
    (tmp_path / "segment-000002.trb").write_bytes(good[1])
    log = _log(tmp_path)
    with caplog.at_level(logging.WARNING, logger="distributed.persistence"):
        assert [r for _, _, r, _ in _replayed(log)] == [[0, 1], [4, 5], [2, 3]]
    assert log.corrupt_records == 4
    offsets = [sum(map(len, parts[:i])) for i in range(len(parts))]
    damaged = [(offsets[i], len(parts[i])) for i in (1, 2, 3, 5)]
    assert [r.name for r in caplog.records] == ["distributed.persistence"] * 4
    messages = [r.getMessage() for r in caplog.records]
    for message, (offset, size) in zip(messages, damaged, strict=True):
        assert f"{seg}: {size} bytes skipped at offset {offset}" in message
    assert (
        "CRC mismatch" in messages[0]
        and "torn tail" not in messages[0]
        and "task 7" in messages[1]
        and "key 3" in messages[2]
    )
    assert "torn tail" in messages[3]


def test_the_interval_bounds_the_time_between_fsyncs(tmp_path, monkeypatch):
    clock = SimpleNamespace(now=100.0)
    synced: list[int] = []
    monkeypatch.setattr(persistence, "time", SimpleNamespace(monotonic=lambda: clock.now))
    monkeypatch.setattr(os, "fsync", synced.append)
    log = _log(tmp_path, segment_rows=4, interval_s=5.0)
    log.sync()  # no segment open yet: nothing to sync, and the interval restarts
    assert synced == []
    fsyncs = []
    for now in (104.9, 105.0, 109.9, 110.0):  # one row each
        clock.now = now
        log.append("mav", make_batch(1, start=len(fsyncs)))
        fsyncs.append(len(synced))
    assert fsyncs == [0, 1, 1, 2]
    clock.now = 111.0
    log.append("mav", make_batch(1))  # rotates: the full segment is synced before it is closed
    assert len(synced) == 3
    log.close()
    assert len(synced) == 4
    log.close()
    assert len(synced) == 4


def _three_segments(path: Path) -> SegmentLog:
    log = _log(path)
    for i in range(3):
        log.append("mav", make_batch(4, start=4 * i))
    return log


def test_prune_deletes_a_segment_once_the_newer_ones_hold_a_rings_worth(tmp_path):
    log = _three_segments(tmp_path)
    log.prune({SIM: 9})
    assert len(_names(tmp_path)) == 3  # the newer two hold 8 < 9
    log.prune({SIM: 8})
    assert _names(tmp_path) == ["segment-000002.trb", "segment-000003.trb"]
    assert log.pruned == {SIM: 4} and _log(tmp_path).pruned == {SIM: 4}
    log.append("mav", make_batch(4, start=12))
    log.prune({SIM: 8})
    assert _names(tmp_path) == ["segment-000003.trb", "segment-000004.trb"]
    assert _log(tmp_path).pruned == {SIM: 8}
    assert not (tmp_path / "pruned.json.tmp").exists()


def test_a_reopened_log_prunes_by_the_rows_it_replayed(tmp_path):
    _three_segments(tmp_path).close()
    again = _log(tmp_path)
    list(again.replay())
    again.prune({SIM: 9})
    assert len(_names(tmp_path)) == 3
    again.prune({SIM: 8})
    assert len(_names(tmp_path)) == 2 and again.pruned == {SIM: 4}


@pytest.mark.parametrize("reopen", [False, True])
def test_a_segment_counts_every_batch_in_it(tmp_path, reopen):
    log = _log(tmp_path, segment_rows=8)
    for i in range(4):
        log.append("mav", make_batch(4, start=4 * i))
    if reopen:
        log.close()
        log = _log(tmp_path, segment_rows=8)
        list(log.replay())
    log.prune({SIM: 8})
    assert _names(tmp_path) == ["segment-000002.trb"] and log.pruned == {SIM: 8}


def test_a_segment_stays_while_newer_ones_hold_none_of_a_source_it_still_holds(tmp_path):
    log = _log(tmp_path)
    log.append("mav", make_batch(4, source="real"))  # the real ring (capacity 2) still holds two of these
    log.append("mav", make_batch(4))
    log.append("mav", make_batch(4, start=4))
    log.prune({("mav", "real"): 2, SIM: 100})
    assert len(_names(tmp_path)) == 3


def test_rows_nothing_holds_any_more_are_pruned_but_the_newest_segment_stays(tmp_path):
    log = _log(tmp_path)
    log.append("gone", make_batch(4, source="real"))  # a task no ring is sized for
    log.append("mav", make_batch(4))
    log.prune({SIM: 100})
    assert _names(tmp_path) == ["segment-000002.trb"] and log.pruned == {("gone", "real"): 4}
    log.prune({})
    assert _names(tmp_path) == ["segment-000002.trb"]
    log.append("mav", make_batch(1))
    assert _rows_per_file(tmp_path) == [4, 1]


def test_a_segment_already_deleted_by_hand_is_pruned_without_error(tmp_path):
    log = _three_segments(tmp_path)
    (tmp_path / "segment-000001.trb").unlink()
    log.prune({SIM: 8})
    assert log.pruned == {SIM: 4}


@pytest.mark.parametrize(
    ("text", "why"),
    [
        ("{not json", "Expecting property name"),
        ('[["mav", "sim"]]', "not enough values to unpack"),
        ("[1]", "cannot unpack non-iterable int"),
        ('[["mav", "sim", "x"]]', "invalid literal for int()"),
    ],
)
def test_an_unreadable_pruned_count_counts_as_none(tmp_path, caplog, text, why):
    (tmp_path / "pruned.json").write_text(text)
    with caplog.at_level(logging.WARNING, logger="distributed.persistence"):
        assert _log(tmp_path).pruned == {}
    assert f"replay log {tmp_path / 'pruned.json'} unreadable (" in caplog.records[0].getMessage()
    assert why in caplog.records[0].getMessage()


def test_a_missing_pruned_count_is_none_and_a_good_one_is_read(tmp_path):
    assert _log(tmp_path).pruned == {}
    (tmp_path / "pruned.json").write_text('[["mav", "sim", 3], ["ship", "real", "4"]]')
    assert _log(tmp_path).pruned == {SIM: 3, ("ship", "real"): 4}
