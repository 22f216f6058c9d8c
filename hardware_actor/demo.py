"""Demonstrations: episodes flown by a scripted controller (or a pilot) stored as ``source="demo"``.

They go to a :class:`TransitionSpool` folder (the same record format as the real transitions), which
:func:`load_demos` reads back as :class:`TransitionBatch` es for the replay.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from envs.mav.layout import PPM, VEL
from hardware_actor.spool import TransitionSpool
from learner.batch import Source, TransitionBatch

DEMO: Source = "demo"


@dataclass(frozen=True)
class ClimbScript:
    """A scripted climb: motors track ``vz_target_m_s`` proportionally, servos return to ``centre_us``;
    ``step_us`` is the PPM step of an action of 1 (``MavConfig.ppm_step_us``)."""

    step_us: float = 200.0
    vz_target_m_s: float = 0.2
    gain: float = 2.0
    centre_us: float = 1500.0

    def __call__(self, obs: np.ndarray, obs_raw: np.ndarray) -> np.ndarray:
        """The action in [-1, 1]^4 for the raw observation (the normalised one is unused)."""
        action = np.empty(4)
        action[:2] = self.gain * (self.vz_target_m_s - obs_raw[VEL][2])
        action[2:] = (self.centre_us - obs_raw[PPM][2:]) / self.step_us
        return np.clip(action, -1.0, 1.0)


def load_demos(folder: Path) -> Iterator[TransitionBatch]:
    """Every demo batch recorded in ``folder``, oldest first; raises ``ValueError`` on a non-demo record
    (a real-transition spool given by mistake) and ``FileNotFoundError`` if nothing was recorded there."""
    if not (folder / "transitions.spool").exists():
        raise FileNotFoundError(f"no demonstrations in {folder} (transitions.spool missing)")
    spool = TransitionSpool(folder, DEMO)
    try:
        for record in spool.records():
            if record.batch.source != DEMO:
                raise ValueError(f"{folder}: record {record.key} has source {record.batch.source!r}")
            yield record.batch
    finally:
        spool.close()
