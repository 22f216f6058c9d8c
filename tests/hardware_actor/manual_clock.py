"""A rig clock that moves only when a test moves it, so the rig's timing decisions come out the same on a
loaded machine as on an idle one (satisfies :class:`hardware_actor.clock.Clock`)."""

from __future__ import annotations


class ManualClock:
    """Rig time ``t`` (s), moved on only by :meth:`sleep` (or by setting ``t``). ``wall`` is the identity, so
    a bounded wait on a condition (a re-arm, an acknowledgement) still waits that long in real time."""

    time_scale = 1.0

    def __init__(self, start: float = 1.0) -> None:
        self.t = start

    def now(self) -> float:
        return self.t

    def wall(self, rig_s: float) -> float:
        return rig_s

    def sleep(self, rig_s: float) -> None:
        if rig_s > 0:
            self.t += rig_s
