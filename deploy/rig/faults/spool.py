"""The fault matrix's spool rows: a flipped byte in a flown spool, the spool folder wiped and a resend;
each delivers into a real replay shard and counts the rows."""

from __future__ import annotations

from pathlib import Path

from deploy.rig.faults.flight import (
    Row,
    emulated,
    fly,
)
from distributed.replay_config import ReplayConfig
from distributed.shard import ReplayShard
from envs.mav.layout import ACT_DIM, OBS_DIM
from hardware_actor.actor import EpisodeReport
from hardware_actor.session import OpenRig
from hardware_actor.spool import SpoolSender, TransitionSpool


def _shard() -> ReplayShard:
    return ReplayShard({"mav": (OBS_DIM, ACT_DIM)}, ReplayConfig(capacity=10_000, min_size=1, persist=False))


def _deliver(spool_dir: Path, shard: ReplayShard) -> TransitionSpool:
    spool = TransitionSpool(spool_dir, "faults")
    sender = SpoolSender(spool, lambda rec: shard.insert("mav", rec.batch, key=rec.key), retry_s=0.01)
    assert sender.drain(timeout=10.0), "the spool did not drain into the replay"
    sender.close()
    return spool


def _fly_at_least(rig: OpenRig, spool_dir: Path, records: int) -> list[EpisodeReport]:
    """Episodes until the spool holds ``records`` records (a trip may cut an episode short)."""
    reports: list[EpisodeReport] = []
    while sum(r.steps for r in reports) < 4 * records:  # fly spools 4 transitions a record
        reports += fly(rig, spool_dir)
    return reports


def spool_byte_flipped(lib: Path, tmp: Path) -> Row:
    """A flipped byte inside one record of a flown spool (a bad sector), found when the spool reopens."""
    with emulated(lib) as rig:
        reports = _fly_at_least(rig, tmp / "spool", 3)
    spool = TransitionSpool(tmp / "spool", "faults")
    records = list(spool.records())
    spool.close()
    path = tmp / "spool" / "transitions.spool"
    data = bytearray(path.read_bytes())
    victim = records[1]
    at = data.find(victim.batch.obs.tobytes()[:16])  # a byte inside the second record's payload
    data[at + 5] ^= 0x40
    path.write_bytes(bytes(data))
    shard = _shard()
    spool = _deliver(tmp / "spool", shard)
    kept, corrupt = list(spool.records()), spool.corrupt_records
    spool.close()
    stored = shard.tables["mav"].stats.inserted["real"]
    flown = sum(r.steps for r in reports)
    ok = corrupt == 1 and len(kept) == len(records) - 1 and stored == flown - len(victim.batch)
    return Row(
        "a flipped byte in the spool",
        "that record is skipped and counted; every other record is kept and reaches the replay once",
        f"{len(records)} records, {corrupt} corrupt, {len(kept)} kept; replay holds {stored} of {flown} "
        f"flown rows (the damaged record held {len(victim.batch)})",
        ok,
        {"records": len(records), "kept": len(kept), "corrupt": corrupt, "stored": stored, "flown": flown,
         "victim_rows": len(victim.batch)},
    )  # fmt: skip


def spool_wiped(lib: Path, tmp: Path) -> Row:
    """The spool folder wiped between two flights (a reinstalled laptop), then a resend after a lost ack."""
    shard = _shard()
    with emulated(lib) as rig:
        first = _fly_at_least(rig, tmp / "spool", 2)
        old = _deliver(tmp / "spool", shard)
        old_keys = {r.key for r in old.records()}
        old.close()
        for f in (tmp / "spool").iterdir():
            f.unlink()
        second = _fly_at_least(rig, tmp / "spool", 2)
    new = _deliver(tmp / "spool", shard)
    new_keys = [r.key for r in new.records()]
    new.close()
    acks = tmp / "spool" / "acks.log"
    acks.write_text("".join(f"{k}\n" for k in new_keys[:-1]))  # the last ack never reached the disk
    _deliver(tmp / "spool", shard).close()
    stored, dupes = shard.tables["mav"].stats.inserted["real"], shard.duplicates
    flown = sum(r.steps for r in first + second)
    ok = stored == flown and dupes == 1 and not old_keys & set(new_keys)
    return Row(
        "spool folder wiped, then a resend",
        "the new spool draws a new epoch: no key collides with the replay's; the resend is dropped once",
        f"replay holds {stored} of {flown} flown rows; {dupes} duplicate dropped; "
        f"key overlap {len(old_keys & set(new_keys))}",
        ok,
        {"stored": stored, "flown": flown, "duplicates": dupes, "overlap": len(old_keys & set(new_keys))},
    )
