"""The rig's clock: seconds of rig time, which run ``time_scale`` times faster than the wall clock.

A real rig runs at ``time_scale`` 1, always. The emulator may run faster than real time (the world, the
firmware's millisecond clock and the mocap stamps all on one scaled clock) so that real-rig experiments
take minutes instead of hours; the actor must then run on the same scale. :class:`RigEnv` checks that
the mocap stamps advance at the rate its clock expects before it flies, so an actor set faster than
real time refuses a real rig (its Vicon stamps in wall time) instead of slewing the PPM ``time_scale``
times too fast.

The rig's timing logic (the serial link's guard, :class:`RigEnv`'s periods, the emulated firmware's
millisecond clock) takes any :class:`Clock`, so a test can run it on a clock it advances by hand.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass
from typing import Protocol


class Clock(Protocol):
    """What the rig's timing logic asks of a clock: rig seconds now, their wall length, sleep, wait."""

    @property
    def time_scale(self) -> float:
        """Rig seconds per wall second."""
        ...

    def now(self) -> float:
        """A monotonic rig time (s); only differences mean anything."""
        ...

    def wall(self, rig_s: float) -> float:
        """How many wall seconds ``rig_s`` rig seconds last."""
        ...

    def sleep(self, rig_s: float) -> None:
        """Sleep ``rig_s`` rig seconds (nothing if negative)."""
        ...


@dataclass(frozen=True)
class RigClock:
    """Rig seconds = wall seconds x ``time_scale``; every timeout and period given to it is in rig seconds."""

    time_scale: float = 1.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.time_scale) and self.time_scale > 0):
            raise ValueError(f"time_scale must be a positive number, got {self.time_scale!r}")

    def now(self) -> float:
        """A monotonic rig time (s); only differences mean anything."""
        return time.monotonic() * self.time_scale

    def stamp(self) -> float:
        """A capture stamp (s) that other processes on the same scale can compare with theirs."""
        return time.time() * self.time_scale

    def wall(self, rig_s: float) -> float:
        """How many wall seconds ``rig_s`` rig seconds last."""
        return rig_s / self.time_scale

    def sleep(self, rig_s: float) -> None:
        """Sleep ``rig_s`` rig seconds (nothing if negative)."""
        if rig_s > 0:
            time.sleep(rig_s / self.time_scale)

    def wait(self, event: threading.Event, rig_s: float | None) -> bool:
        """``event.wait`` for ``rig_s`` rig seconds (None: forever)."""
        return event.wait(None if rig_s is None else max(0.0, rig_s) / self.time_scale)


REAL_TIME = RigClock()
