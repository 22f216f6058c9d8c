"""The transition spool: nothing lost and nothing duplicated across sink outages and process restarts."""

from __future__ import annotations

import subprocess
import sys
import threading
from pathlib import Path

import numpy as np

from hardware_actor.spool import SpoolRecord, SpoolSender, TransitionSpool
from learner.batch import TransitionBatch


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


def test_outage_and_lost_acks_lose_nothing_and_store_nothing_twice(tmp_path: Path) -> None:
    spool, replay = TransitionSpool(tmp_path, "rig0"), Replay()
    replay.outage = True
    sender = SpoolSender(spool, replay.insert, retry_s=0.01)
    for i in range(5):
        spool.append(batch(i))
        sender.notify()
    assert not sender.drain(timeout=0.2) and sender.failures >= 1 and not replay.stored
    replay.outage, replay.lose_ack = False, {"rig0:2"}
    assert sender.drain(timeout=5.0)
    assert sorted(replay.stored) == [f"rig0:{i}" for i in range(5)]
    for i in range(5):
        np.testing.assert_array_equal(replay.stored[f"rig0:{i}"].reward, batch(i).reward)
    delivered = [k for k in replay.calls if k != "rig0:0"]  # rig0:0 was retried during the outage
    assert delivered.count("rig0:2") == 2 and all(delivered.count(f"rig0:{i}") == 1 for i in (1, 3, 4))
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
    assert replay.calls == [f"rig0:{i}" for i in (2, 3, 4, 5)]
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
    np.testing.assert_array_equal(reopened.read(2).batch.obs, batch(2).obs)
    assert reopened.append(batch(3)) == 3 and reopened.read(3).batch.reward[0] == 300
