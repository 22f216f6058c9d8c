"""What every row of the fault matrix shares: the task and its timing, the scripted laptop policy, a
flight on the emulated rig, and the check of the firmware's PPM trace against the action envelope."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hardware_actor.actor import EpisodeReport, fly_to_spool
from hardware_actor.emulator.arduino import PpmSample
from hardware_actor.emulator.ppm_trace import envelope_violations
from hardware_actor.safety import SafetyLimits
from hardware_actor.session import OpenRig, RigPorts, open_rig
from hardware_actor.spool import TransitionSpool

TASK = "tether/MAV-StringClimb-v0"
TIME_SCALE = 0.5  # rig seconds per wall second in the emulated rows
STEPS = 12  # control steps per episode at the task's 5 Hz
PERIOD_S = 0.2
LIMITS = SafetyLimits()
LAPTOP_FAULTS = frozenset(
    {"link_failsafe", "link_refused", "telemetry_lost", "control_stalled", "stale_mocap"}
)


@dataclass(frozen=True)
class Row:
    """One row of the matrix: the fault, what must happen, what did, and the data the verdict rests on."""

    fault: str
    expected: str
    observed: str
    passed: bool
    data: dict[str, Any] = field(default_factory=dict)


class Sway:
    """The scripted laptop policy: throttle down from the trim for three steps, then motors up and down by
    60 us in pairs of steps (so every reversal needs the envelope's hold), servos alternating by 20 us.
    The MAV hangs and swings on its string; it does not tumble."""

    def __init__(self) -> None:
        self.k = 0

    def __call__(self, obs: np.ndarray, obs_raw: np.ndarray) -> np.ndarray:
        k, self.k = self.k, self.k + 1
        motor = -1.0 if k < 3 else (0.3 if ((k - 3) // 2) % 2 == 0 else -0.3)
        servo = 0.1 if k % 2 else -0.1
        return np.array([motor, motor, servo, -servo])


def armed_trace(trace: list[PpmSample]) -> list[PpmSample]:
    """The trace from the first moment the firmware was armed (it boots in failsafe)."""
    first = next((i for i, s in enumerate(trace) if not s.failsafe), len(trace))
    return trace[first:]


def check_trace(trace: list[PpmSample]) -> tuple[list[str], bool]:
    """Envelope violations of the armed trace, and whether the firmware fell into failsafe in it."""
    armed = armed_trace(trace)
    return envelope_violations(armed, LIMITS.envelope, LIMITS.neutral, PERIOD_S), any(
        s.failsafe for s in armed
    )


@contextmanager
def emulated(lib: Path, seed: int = 0, estop: Callable[[], bool] = lambda: False) -> Iterator[OpenRig]:
    ports = RigPorts(emulate=True, firmware_lib=lib, seed=seed, time_scale=TIME_SCALE)
    with open_rig(ports, TASK, estop, max_episode_steps=STEPS) as rig:
        yield rig


def fly(
    rig: OpenRig, spool_dir: Path, episodes: int = 1, hooks: dict[int, Callable[[], None]] | None = None
) -> list[EpisodeReport]:
    """Fly ``episodes`` with a fresh :class:`Sway` each into a spool; ``hooks[k]`` runs just before the
    k-th action of the flight."""
    hooks, step, reports = hooks or {}, [0], []
    spool = TransitionSpool(spool_dir, "faults")
    try:
        for _ in range(episodes):
            sway = Sway()

            def act(obs: np.ndarray, raw: np.ndarray, sway: Sway = sway) -> np.ndarray:
                if hook := hooks.get(step[0]):
                    hook()
                step[0] += 1
                return sway(obs, raw)

            reports += fly_to_spool(rig.env, act, spool, 1, source="real", chunk_size=4)
    finally:
        spool.close()
    return reports


def describe(reports: list[EpisodeReport], violations: list[str], failsafe: bool, **extra: Any) -> str:
    episodes = ", ".join(f"{r.steps}/{STEPS} steps ({r.safety or 'no trip'})" for r in reports)
    more = "".join(f", {k} {v}" for k, v in extra.items())
    fs = "firmware failsafe" if failsafe else "firmware never failsafe"
    return f"{episodes}; {fs}; {len(violations)} envelope violations{more}"


def wait_for(cond: Callable[[], object], timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not cond():
        if time.monotonic() > deadline:
            raise TimeoutError(f"fault matrix: timed out waiting for {what}")
        time.sleep(0.01)
