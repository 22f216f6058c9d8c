"""Figure 4: bytes a replay shard holds for the MAV task vs the raw bytes of the transitions it stores."""

from __future__ import annotations

import json
import subprocess
import sys
from typing import Any

import numpy as np
import psutil

from deploy.bench.common import MAV_DIMS, TASK, synthetic_batch
from distributed.cluster import PROJECT_ROOT
from distributed.replay_config import ReplayConfig
from distributed.shard import ReplayShard

MEMORY_GOAL = 1.25
CHUNK = 10_000


def raw_bytes_per_row(obs_dim: int, act_dim: int) -> int:
    """``(s, a, r, s', terminated)`` as float32 and one bool byte: the least any buffer must keep."""
    return 4 * (2 * obs_dim + act_dim + 1) + 1


def replay_memory(rows: int) -> dict[str, Any]:
    """Fill a shard of capacity ``rows`` with ``rows`` MAV transitions; its ring bytes and RSS growth."""
    proc = psutil.Process()
    batch = synthetic_batch(CHUNK, *MAV_DIMS)  # one chunk, inserted again and again: no garbage
    cfg = ReplayConfig(capacity=rows, min_size=1, samples_per_insert=None, persist=False)
    rss0 = proc.memory_info().rss
    shard = ReplayShard({TASK: MAV_DIMS}, cfg)
    for _ in range(int(np.ceil(rows / CHUNK))):
        shard.insert(TASK, batch)
    rss_growth = proc.memory_info().rss - rss0
    raw = rows * raw_bytes_per_row(*MAV_DIMS)
    ring = shard.nbytes()
    return {
        "rows": rows,
        "raw_bytes": raw,
        "ring_bytes": ring,
        "rss_growth_bytes": rss_growth,
        "ring_ratio": ring / raw,
        "rss_ratio": rss_growth / raw,
        "goal": MEMORY_GOAL,
        "goal_met": bool(max(ring, rss_growth) / raw <= MEMORY_GOAL),
    }


def replay_memory_fresh(rows: int) -> dict[str, Any]:
    """:func:`replay_memory` in a fresh Python process, so no earlier allocation hides or adds RSS."""
    out = subprocess.run(
        [sys.executable, "-m", "deploy.bench.memory", str(rows)],
        check=True,
        capture_output=True,
        text=True,
        cwd=PROJECT_ROOT,
    )
    return json.loads(out.stdout)


if __name__ == "__main__":
    print(json.dumps(replay_memory(int(sys.argv[1]))))
