"""Check a trace of the firmware's PPM output against the action envelope, whatever happened to the link.

The fault matrix (:mod:`hardware_actor.fault_matrix`) flies the rig through faults and hands the emulated
Arduino's output trace here. A change to the idle pose (a trip, the firmware's failsafe) may come at any
moment and by any amount; every other change must stay inside the envelope: in range, at most
``step_us(dt)`` on every channel (``dt`` since the previous change, plus ``slack_s`` for the serial line's
timing), no motor reversing within one held period, and idle left no sooner than one period after it
was reached (no full -> idle -> full).
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import pairwise

from envs.mav.envelope import ActionEnvelope
from hardware_actor.emulator.arduino import PPM, PpmSample


def envelope_violations(
    trace: Sequence[PpmSample], envelope: ActionEnvelope, idle: PPM, period_s: float, slack_s: float = 0.01
) -> list[str]:
    """Every change in ``trace`` (rig-time samples, oldest first) that the envelope forbids, described."""
    out: list[str] = []
    idle_at = trace[0].t if trace and trace[0].ppm == idle else None
    last_move: dict[int, tuple[float, int]] = {}  # motor channel -> (time, sign) of its last move
    for prev, cur in pairwise(trace):
        at = f"t={cur.t:.3f} s {prev.ppm} -> {cur.ppm}"
        if not all(envelope.ppm_min_us <= v <= envelope.ppm_max_us for v in cur.ppm):
            out.append(f"{at}: out of range")
        if cur.ppm == prev.ppm:
            continue
        if cur.ppm == idle:  # a trip or the firmware's failsafe: allowed at once, by any amount
            idle_at = cur.t
            last_move.clear()
            continue
        if prev.ppm == idle and idle_at is not None and cur.t - idle_at < period_s - slack_s:
            out.append(f"{at}: left idle {1000 * (cur.t - idle_at):.0f} ms after reaching it")
        allowed = envelope.step_us(cur.t - prev.t + slack_s)
        if any(abs(b - a) > allowed for a, b in zip(prev.ppm, cur.ppm, strict=True)):
            out.append(f"{at}: a step beyond {allowed:.0f} us")
        for ch in envelope.motor_channels:
            step = cur.ppm[ch] - prev.ppm[ch]
            if step == 0:
                continue
            sign = 1 if step > 0 else -1
            before = last_move.get(ch)
            if before is not None and before[1] != sign and cur.t - before[0] < 1.5 * period_s - slack_s:
                out.append(
                    f"{at}: motor {ch} reversed {1000 * (cur.t - before[0]):.0f} ms after its last move"
                )
            last_move[ch] = (cur.t, sign)
    return out
