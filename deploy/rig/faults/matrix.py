"""The fault matrix's rows by name, the runner and its table."""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from pathlib import Path

from deploy.rig.faults.flight import Row
from deploy.rig.faults.laptop import laptop_stall
from deploy.rig.faults.learner import estop_during_train, learner_unreachable
from deploy.rig.faults.link import cable_cut, frames_dropped, future_datagram, mocap_stopped
from deploy.rig.faults.spool import spool_byte_flipped, spool_wiped
from hardware_actor.session import firmware_library

ROWS: dict[str, Callable[[Path, Path], Row]] = {
    "drop1": frames_dropped(1),
    "drop2": frames_dropped(2),
    "drop5": frames_dropped(5),
    "stall150": laptop_stall(0.15),
    "stall400": laptop_stall(0.4),
    "cut": cable_cut,
    "mocap": mocap_stopped,
    "future": future_datagram,
    "spool_flip": spool_byte_flipped,
    "spool_wipe": spool_wiped,
    "estop_train": estop_during_train,
    "learner": learner_unreachable,
}


def run_rows(names: list[str] | None = None, lib: Path | None = None) -> list[Row]:
    """Run the named rows (default all), each in a fresh temporary folder."""
    lib = firmware_library(lib)
    rows = []
    for name in names or list(ROWS):
        with tempfile.TemporaryDirectory(prefix=f"tether-faults-{name}-") as tmp:
            rows.append(ROWS[name](lib, Path(tmp)))
    return rows


def table(rows: list[Row]) -> str:
    """The matrix as a markdown table: fault, expected, observed, verdict."""
    lines = ["| fault | expected | observed | |", "|---|---|---|---|"]
    lines += [f"| {r.fault} | {r.expected} | {r.observed} | {'pass' if r.passed else 'FAIL'} |" for r in rows]
    return "\n".join(lines)
