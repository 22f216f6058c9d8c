"""The transition spool: nothing lost and nothing duplicated across sink outages, process restarts,
damaged bytes, cut files and wiped folders."""

from __future__ import annotations

import json
import shutil
import struct
import subprocess
import sys
import threading
import zlib
from pathlib import Path

import msgpack
import numpy as np
import pytest

from distributed.replay_config import ReplayConfig
from distributed.shard import ReplayShard
from hardware_actor.spool import SpoolRecord, SpoolSender, TransitionSpool
from learner.batch import TransitionBatch

HEADER = struct.Struct("<4sII")  # every spool record's framing: magic, payload length, crc32


def batch(i: int, n: int = 3) -> TransitionBatch:
    """A small real-source batch whose rewards identify it."""
    return TransitionBatch(
        obs=np.full((n, 23), i, np.float32),
        action=np.zeros((n, 4), np.float32),
        reward=np.arange(n, dtype=np.float32) + 100 * i,
        next_obs=np.full((n, 23), i + 1, np.float32),
        terminated=np.zeros(n, bool),
        truncated=np.zeros(n, bool),
        discount=np.full(n, 0.99, np.float32),
        source="real",
        actor_id="rig0",
        policy_version=np.full(n, i, np.int64),
    )


class Replay:
    """A sink that stores by idempotency key; ``outage`` makes it refuse, ``lose_ack`` store-then-time-out."""

    def __init__(self) -> None:
        self.stored: dict[str, TransitionBatch] = {}
        self.calls: list[str] = []
        self.outage = False
        self.lose_ack: set[str] = set()
        self.lock = threading.Lock()

    def insert(self, rec: SpoolRecord) -> None:
        with self.lock:
            self.calls.append(rec.key)
            if self.outage:
                raise ConnectionError("replay is down")
            self.stored.setdefault(rec.key, rec.batch)
            if rec.key in self.lose_ack:
                self.lose_ack.discard(rec.key)
                raise TimeoutError("stored, but the reply was lost")


def spooled(folder: Path, n: int, acked: int = 0) -> list[str]:
    """Spool ``batch(0) .. batch(n - 1)`` into ``folder``, acknowledge the first ``acked``; their keys."""
    spool = TransitionSpool(folder, "rig0")
    keys = [spool.read(spool.append(batch(i))).key for i in range(n)]
    for seq in range(acked):
        spool.ack(seq)
    spool.close()
    return keys


def offsets(path: Path) -> list[int]:
    """Where each record of the file starts, from the framing alone."""
    data, pos, out = path.read_bytes(), 0, []
    while pos < len(data):
        out.append(pos)
        pos += HEADER.size + HEADER.unpack_from(data, pos)[1]
    return out


def flip(path: Path, at: int) -> None:
    data = bytearray(path.read_bytes())
    data[at] ^= 0xFF
    path.write_bytes(bytes(data))


def drain(spool: TransitionSpool, send) -> None:
    sender = SpoolSender(spool, send, retry_s=0.01)
    assert sender.drain(timeout=5.0)
    sender.close()


def test_outage_and_lost_acks_lose_nothing_and_store_nothing_twice(tmp_path: Path) -> None:
    spool, replay = TransitionSpool(tmp_path, "rig0"), Replay()
    replay.outage = True
    sender = SpoolSender(spool, replay.insert, retry_s=0.01)
    for i in range(5):
        spool.append(batch(i))
        sender.notify()
    assert not sender.drain(timeout=0.2) and sender.failures >= 1 and not replay.stored
    keys = [spool.read(i).key for i in range(5)]
    epoch = json.loads((tmp_path / "spool.json").read_text())["epoch"]
    assert keys == [f"rig0:{epoch}:{i}" for i in range(5)]
    replay.outage, replay.lose_ack = False, {keys[2]}
    assert sender.drain(timeout=5.0)
    assert sorted(replay.stored) == keys
    for i in range(5):
        np.testing.assert_array_equal(replay.stored[keys[i]].reward, batch(i).reward)
    delivered = [k for k in replay.calls if k != keys[0]]  # record 0 was retried during the outage
    assert delivered.count(keys[2]) == 2 and all(delivered.count(keys[i]) == 1 for i in (1, 3, 4))
    sender.close()
    spool.close()


CHILD = """
import os, sys
sys.path[:0] = [{root!r}, {tests!r}]
from pathlib import Path
from hardware_actor.spool import TransitionSpool
from test_hw_spool import batch
spool = TransitionSpool(Path({folder!r}), "rig0")
for i in range(6):
    spool.append(batch(i))
spool.ack(0)
spool.ack(1)
os._exit(0)  # die without closing anything, like a crash
"""


def test_unacked_records_survive_a_process_crash_and_are_sent_once(tmp_path: Path) -> None:
    root, tests = str(Path(__file__).parents[2]), str(Path(__file__).parent)
    code = CHILD.format(root=root, tests=tests, folder=str(tmp_path))
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)
    spool, replay = TransitionSpool(tmp_path, "rig0"), Replay()
    assert spool.pending() == [2, 3, 4, 5]
    sender = SpoolSender(spool, replay.insert, retry_s=0.01)
    assert sender.drain(timeout=5.0)
    assert replay.calls == [spool.read(i).key for i in (2, 3, 4, 5)]
    sender.close()  # stop sending first, so record 6 deterministically stays unsent
    assert spool.append(batch(6)) == 6  # numbering continues after the restart
    spool.close()
    assert TransitionSpool(tmp_path, "rig0").pending() == [6]


def test_a_torn_last_record_is_cut_and_the_rest_kept(tmp_path: Path) -> None:
    spool = TransitionSpool(tmp_path, "rig0")
    for i in range(3):
        spool.append(batch(i))
    spool.close()
    whole = (tmp_path / "transitions.spool").read_bytes()
    (tmp_path / "transitions.spool").write_bytes(whole + whole[:40])  # a half-written fourth record
    reopened = TransitionSpool(tmp_path, "rig0")
    assert reopened.recovered_torn_bytes == 40 and reopened.pending() == [0, 1, 2]
    assert reopened.corrupt_records == 0 and (tmp_path / "transitions.spool").read_bytes() == whole
    np.testing.assert_array_equal(reopened.read(2).batch.obs, batch(2).obs)
    assert reopened.append(batch(3)) == 3 and reopened.read(3).batch.reward[0] == 300


def test_a_flipped_byte_in_the_middle_costs_only_that_record(tmp_path: Path) -> None:
    keys = spooled(tmp_path, 20, acked=5)
    path = tmp_path / "transitions.spool"
    size, (at, end) = path.stat().st_size, offsets(path)[3:5]
    flip(path, at + HEADER.size + 200)  # inside record 3's arrays
    spool, replay = TransitionSpool(tmp_path, "rig0"), Replay()
    assert [r.seq for r in spool.records()] == [i for i in range(20) if i != 3]
    assert spool.pending() == list(range(5, 20))
    assert (spool.corrupt_records, spool.corrupt_bytes) == (1, end - at)
    assert spool.recovered_torn_bytes == 0 and path.stat().st_size == size  # the damage stays in place
    drain(spool, replay.insert)
    assert replay.calls == keys[5:]  # every record not yet acknowledged, in order, once
    for i in range(5, 20):
        np.testing.assert_array_equal(replay.stored[keys[i]].obs, batch(i).obs)
    spool.close()
    again = TransitionSpool(tmp_path, "rig0")  # the next open skips it again and has nothing to send
    assert again.corrupt_records == 1 and len(list(again.records())) == 19 and again.pending() == []


@pytest.mark.parametrize("byte", [0, 3], ids=["length-low-byte", "length-high-byte"])
def test_a_flipped_length_field_resyncs_at_the_next_record(tmp_path: Path, byte: int) -> None:
    keys = spooled(tmp_path, 10)
    path = tmp_path / "transitions.spool"
    flip(path, offsets(path)[4] + 4 + byte)  # record 4's length: a little off, or past the end of the file
    spool, replay = TransitionSpool(tmp_path, "rig0"), Replay()
    assert spool.pending() == [0, 1, 2, 3, 5, 6, 7, 8, 9]
    assert spool.corrupt_records == 1 and spool.recovered_torn_bytes == 0
    drain(spool, replay.insert)
    assert sorted(replay.stored) == sorted(keys[:4] + keys[5:])
    for i in (0, 5, 9):
        np.testing.assert_array_equal(replay.stored[keys[i]].reward, batch(i).reward)


@pytest.mark.parametrize("cut", ["truncate", "delete"])
def test_seqs_are_never_reused_after_the_records_file_is_cut(tmp_path: Path, cut: str) -> None:
    old = spooled(tmp_path, 5, acked=5)  # all delivered, so the replay holds these keys
    path = tmp_path / "transitions.spool"
    if cut == "truncate":
        with open(path, "r+b") as f:
            f.truncate(offsets(path)[2])
    else:
        path.unlink()
    spool, replay = TransitionSpool(tmp_path, "rig0"), Replay()
    seq = spool.append(batch(7))
    key = spool.read(seq).key
    assert seq == 5 and key not in old and key.rsplit(":", 1)[0] == old[0].rsplit(":", 1)[0]  # same epoch
    assert spool.pending() == [5]  # not taken for the acknowledged record that once had this seq
    drain(spool, replay.insert)
    assert replay.calls == [key] and replay.stored[key].reward[0] == 700
    spool.close()
    assert TransitionSpool(tmp_path, "rig0").pending() == []


def test_a_wiped_folder_gets_a_new_epoch_whose_records_the_replay_stores(tmp_path: Path) -> None:
    folder, replay_dir = tmp_path / "spool", tmp_path / "replay"

    def shard() -> ReplayShard:
        return ReplayShard({"mav": (23, 4)}, ReplayConfig(min_size=1), persist_dir=replay_dir)

    def stored_rewards(s: ReplayShard) -> list[float]:
        ring = s.tables["mav"].rings["real"]
        return sorted(ring.data["reward"][: ring.size].tolist())

    first = shard()
    spool = TransitionSpool(folder, "rig0")
    for i in range(3):
        spool.append(batch(i))
    drain(spool, lambda rec: first.insert("mav", rec.batch, key=rec.key))
    old_keys = [rec.key for rec in spool.records()]
    spool.close()
    first.sync()
    shutil.rmtree(folder)  # a new laptop, or a folder wiped by hand
    replay = shard()  # restarted from disk: it still holds the old epoch's keys
    assert replay.restored_rows == 9
    spool = TransitionSpool(folder, "rig0")
    for i in range(10, 13):
        spool.append(batch(i))
    drain(spool, lambda rec: replay.insert("mav", rec.batch, key=rec.key))
    want = sorted(r for i in (0, 1, 2, 10, 11, 12) for r in batch(i).reward.tolist())
    assert replay.duplicates == 0 and stored_rewards(replay) == want  # none dropped as a duplicate
    new_keys = [rec.key for rec in spool.records()]
    assert [k.rsplit(":", 1)[1] for k in new_keys] == ["0", "1", "2"] and not set(new_keys) & set(old_keys)
    assert new_keys[0].split(":")[1] != old_keys[0].split(":")[1]  # a new epoch
    resent = spool.read(1)  # a true resend (the ack was lost): dropped
    replay.insert("mav", resent.batch, key=resent.key)
    assert replay.duplicates == 1 and stored_rewards(replay) == want


def _old_format_record(seq: int, b: TransitionBatch) -> bytes:
    """A record exactly as spools of earlier versions wrote it (magic TSP1)."""
    arrays = {
        k: {"dtype": v.dtype.str, "shape": list(v.shape), "data": np.ascontiguousarray(v).tobytes()}
        for k, v in b.arrays().items()
    }
    meta = {"seq": seq, "source": b.source, "actor_id": b.actor_id}
    payload = msgpack.packb({**meta, "arrays": arrays}, use_bin_type=True)
    return HEADER.pack(b"TSP1", len(payload), zlib.crc32(payload)) + payload


def test_an_old_format_spool_still_loads_with_its_old_keys(tmp_path: Path) -> None:
    (tmp_path / "transitions.spool").write_bytes(b"".join(_old_format_record(i, batch(i)) for i in range(4)))
    (tmp_path / "acks.log").write_text("0\n1\n5\n")  # 5: a stale ack of a seq an old version reused
    spool = TransitionSpool(tmp_path, "rig0")
    assert [r.key for r in spool.records()] == [f"rig0:{i}" for i in range(4)]
    for rec in spool.records():
        np.testing.assert_array_equal(rec.batch.obs, batch(rec.seq).obs)
        assert rec.batch.policy_version.dtype == np.int64 and rec.batch.terminated.dtype == bool
    assert spool.pending() == [2, 3]
    assert spool.append(batch(4)) == 4 and spool.append(batch(5)) == 5
    assert spool.pending() == [2, 3, 4, 5]  # the plain "5" acknowledges only an old record 5
    spool.ack(2)
    spool.close()
    spool, replay = TransitionSpool(tmp_path, "rig0"), Replay()
    assert spool.pending() == [3, 4, 5]
    drain(spool, replay.insert)
    epoch = json.loads((tmp_path / "spool.json").read_text())["epoch"]
    assert replay.calls == ["rig0:3", f"rig0:{epoch}:4", f"rig0:{epoch}:5"]


def test_a_torn_last_ack_line_is_ignored(tmp_path: Path) -> None:
    keys = spooled(tmp_path, 3, acked=2)
    with open(tmp_path / "acks.log", "a") as f:
        f.write(keys[2][:-1])  # a crash mid-write of the ack of record 2
    spool = TransitionSpool(tmp_path, "rig0")
    assert spool.pending() == [2]
    spool.ack(2)
    spool.close()
    assert (tmp_path / "acks.log").read_text().split("\n") == [*keys, ""]
    assert TransitionSpool(tmp_path, "rig0").pending() == []
