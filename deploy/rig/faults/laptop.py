"""The fault matrix's laptop-stall rows: the laptop stack in its own process (``python -m
deploy.rig.faults.laptop``, the same ``open_rig`` stack as ``tether rig record``), frozen with SIGSTOP."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import threading
from collections.abc import Callable
from pathlib import Path

from deploy.rig.faults.flight import (
    LAPTOP_FAULTS,
    LIMITS,
    STEPS,
    TASK,
    TIME_SCALE,
    Row,
    armed_trace,
    check_trace,
    fly,
    wait_for,
)
from hardware_actor.emulator.arduino import PpmSample
from hardware_actor.emulator.rig import EmulatorConfig, RigEmulator
from hardware_actor.ros_bridge.launch import REPO_ROOT, free_port
from hardware_actor.session import RigPorts, open_rig


def laptop_stall(stall_s: float) -> Callable[[Path, Path], Row]:
    """The whole laptop process frozen (SIGSTOP) for ``stall_s`` mid-episode; the laptop (this module's
    ``laptop`` command: the same ``open_rig`` stack as ``tether rig record``) runs in its own process."""

    def row(lib: Path, tmp: Path) -> Row:
        port = free_port()
        with RigEmulator(EmulatorConfig(("127.0.0.1", port), time_scale=TIME_SCALE), lib) as emu:
            cmd = [sys.executable, "-m", "deploy.rig.faults.laptop", emu.arduino.slave_path, str(port)]
            laptop = subprocess.Popen(
                cmd, cwd=REPO_ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                text=True,
            )  # fmt: skip
            lines = _Lines(laptop, emu)
            assert laptop.stdin is not None
            laptop.stdin.write("y\n")  # the operator's go
            laptop.stdin.flush()
            wait_for(lambda: len(armed_trace(list(emu.arduino.trace))) >= 8, 60.0, "the episode under way")
            stopped_at = emu.clock.now()
            os.kill(laptop.pid, signal.SIGSTOP)
            emu.clock.sleep(stall_s)
            os.kill(laptop.pid, signal.SIGCONT)
            line, ended_at = lines.wait("episode 1:", 60.0)
            laptop.wait(timeout=30)
            trace = [s for s in emu.arduino.trace if s.t <= ended_at]  # the laptop's exit then fails safe
        violations, failsafe = check_trace(trace)
        safety = line.rpartition("safety ")[2]
        idle_after_failsafe = _idle_after_first_failsafe([s for s in trace if s.t > stopped_at])
        if stall_s < 0.3 - 0.02 - 0.02:  # shorter than the watchdog less a keepalive period (and a margin)
            expected = "no trip: the firmware never sees 300 ms without a frame; the episode completes"
            ok = safety == "None" and not failsafe and not violations and f"{STEPS} steps" in line
        else:
            expected = (
                "firmware failsafe at 300 ms, latched: idle until the laptop re-arms; the laptop sees it and "
                "ends the episode (truncated); no full -> idle -> full"
            )
            ok = failsafe and idle_after_failsafe and safety in LAPTOP_FAULTS and not violations
        observed = f"{line!r}; {len(violations)} envelope violations; "
        observed += "firmware failsafe, " + (
            "idle held after it" if idle_after_failsafe else "LEFT idle after it"
        )
        if not failsafe:
            observed = f"{line!r}; {len(violations)} envelope violations; firmware never failsafe"
        return Row(
            f"laptop stalled {1000 * stall_s:.0f} ms", expected, observed, ok,
            {"line": line, "safety": safety, "failsafe": failsafe, "violations": violations,
             "idle_after_failsafe": idle_after_failsafe, "output": lines.text()},
        )  # fmt: skip

    return row


class _Lines:
    """The laptop process's output, each line stamped with the emulator's rig time when it arrived."""

    def __init__(self, proc: subprocess.Popen[str], emu: RigEmulator) -> None:
        self.got: list[tuple[float, str]] = []
        self._cond = threading.Condition()
        self._emu = emu
        threading.Thread(target=self._pump, args=(proc,), daemon=True).start()

    def _pump(self, proc: subprocess.Popen[str]) -> None:
        assert proc.stdout is not None
        for line in proc.stdout:
            with self._cond:
                self.got.append((self._emu.clock.now(), line.rstrip("\n")))
                self._cond.notify_all()

    def wait(self, prefix: str, timeout_s: float) -> tuple[str, float]:
        """The first line starting with ``prefix`` and its rig time; TimeoutError after ``timeout_s``."""
        with self._cond:
            found = lambda: next(((x, t) for t, x in self.got if x.startswith(prefix)), None)  # noqa: E731
            if not self._cond.wait_for(lambda: found() is not None, timeout_s):
                raise TimeoutError(f"the laptop printed no {prefix!r} line: {self.text()[-1000:]}")
            line = found()
            assert line is not None
            return line

    def text(self) -> str:
        with self._cond:
            return "\n".join(x for _, x in self.got)


def _idle_after_first_failsafe(trace: list[PpmSample]) -> bool:
    """True when, once the firmware fell into failsafe, the output never left idle again."""
    first = next((i for i, s in enumerate(trace) if s.failsafe), None)
    return first is not None and all(s.ppm == LIMITS.neutral for s in trace[first:])


def laptop(serial: str, mocap_port: int) -> None:
    """The laptop of the stall rows: one :class:`Sway` episode on the real ports, the operator's go on
    stdin; prints ``episode 1: ...`` when it ends."""
    with open_rig(
        RigPorts(serial=serial, mocap_port=mocap_port, time_scale=TIME_SCALE),
        TASK,
        lambda: False,
        max_episode_steps=STEPS,
    ) as rig:
        with tempfile.TemporaryDirectory(prefix="tether-faults-laptop-") as tmp:
            (report,) = fly(rig, Path(tmp))
    print(report.line(1), flush=True)


if __name__ == "__main__":
    laptop(sys.argv[1], int(sys.argv[2]))
