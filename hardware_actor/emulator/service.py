"""``tether rig emulate``: run the rig emulator until stopped, announce its endpoints, inject faults.

With ``ros`` the mocap goes through a private roscore: the emulator feeds ``ros_bridge.publisher`` (the
three VRPN topics) and ``ros_bridge.node`` merges them and forwards to ``mocap_port``, as on the real rig.
"""

from __future__ import annotations

import queue
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path

from hardware_actor.emulator.rig import EmulatorConfig, RigEmulator
from hardware_actor.ros_bridge.common import load_config
from hardware_actor.ros_bridge.launch import REPO_ROOT, RosCore, free_port

FAULT_KINDS = ("pause", "freeze", "cut")


@dataclass(frozen=True)
class Fault:
    """``kind`` (pause: mocap stops; freeze: mocap repeats its last values; cut: serial cable pulled)
    starting ``at_s`` after start, for ``duration_s`` (None: until the end)."""

    kind: str
    at_s: float
    duration_s: float | None = None

    @classmethod
    def parse(cls, text: str) -> Fault:
        """``KIND@AT`` or ``KIND@AT+DURATION`` (seconds), e.g. ``cut@5+2``; raises ``ValueError``."""
        kind, _, when = text.partition("@")
        at, _, duration = when.partition("+")
        if kind not in FAULT_KINDS or not at:
            raise ValueError(f"fault {text!r}: expected KIND@AT[+DURATION] with KIND in {FAULT_KINDS}")
        return cls(kind, float(at), float(duration) if duration else None)


@dataclass(frozen=True)
class EmulateOptions:
    """What ``tether rig emulate`` runs: where mocap goes, the noise/fault knobs, ROS or plain UDP, and the
    time scale (fault times and the duration are in rig seconds)."""

    mocap_port: int = 9870
    seed: int = 0
    mocap_drop: float = 0.0
    mocap_delay_s: float = 0.0
    faults: tuple[Fault, ...] = ()
    ros: bool = False
    duration_s: float | None = None
    time_scale: float = 1.0


def _fault_event(emu: RigEmulator, kind: str) -> threading.Event:
    return {"pause": emu.pause_mocap, "freeze": emu.freeze_mocap, "cut": emu.arduino.cut}[kind]


def _timeline(faults: tuple[Fault, ...]) -> list[tuple[float, str, bool]]:
    """(time, kind, on) switch points, in time order."""
    points = [(f.at_s, f.kind, True) for f in faults]
    points += [(f.at_s + f.duration_s, f.kind, False) for f in faults if f.duration_s is not None]
    return sorted(points)


def _start_ros(parts: ExitStack, mocap_port: int, announce: Callable[[str], None]) -> tuple[str, int]:
    """roscore + publisher + bridge; returns where the emulator must send its frames."""
    listen = free_port()
    home = Path(parts.enter_context(tempfile.TemporaryDirectory(prefix="tether-ros-")))
    core = parts.enter_context(RosCore(home))
    cfg = load_config(None)
    topics = [cfg["pose_topic"], cfg["twist_topic"], cfg["accel_topic"]]
    core.node("hardware_actor.ros_bridge.publisher", "--listen-port", str(listen))
    core.node("hardware_actor.ros_bridge.node", "--udp-port", str(mocap_port))
    core.wait_for_topics(topics, topics)
    announce(f"ros: {core.uri} topics {' '.join(topics)}")
    return ("127.0.0.1", listen)


def run_emulator(
    opts: EmulateOptions, firmware_lib: Path, stop: threading.Event, announce: Callable[[str], None] = print
) -> None:
    """Run until ``stop`` is set (or ``duration_s`` passed); announces the serial port and mocap target
    first (``serial: PATH``, ``mocap: udp HOST:PORT``), then every fault switch."""
    with ExitStack() as parts:
        target = ("127.0.0.1", opts.mocap_port)
        if opts.ros:
            target = _start_ros(parts, opts.mocap_port, announce)
        cfg = EmulatorConfig(
            target, seed=opts.seed, mocap_drop=opts.mocap_drop, mocap_delay_s=opts.mocap_delay_s,
            time_scale=opts.time_scale,
        )  # fmt: skip
        emu = parts.enter_context(RigEmulator(cfg, firmware_lib))
        announce(f"serial: {emu.arduino.slave_path}")
        announce(f"mocap: udp 127.0.0.1:{opts.mocap_port}")
        clock = emu.clock
        start = clock.now()
        for at, kind, on in _timeline(opts.faults):
            if clock.wait(stop, start + at - clock.now()):
                return
            (_fault_event(emu, kind).set if on else _fault_event(emu, kind).clear)()
            announce(f"fault: {kind} {'on' if on else 'off'} at {clock.now() - start:.2f} s")
        clock.wait(stop, None if opts.duration_s is None else start + opts.duration_s - clock.now())


class EmulatorProcess:
    """``tether rig emulate ARGS`` in a child process (its own GIL, as a separate machine would be);
    ``serial`` is the pty it announced. Stopped with SIGINT on exit (exit code in ``returncode``)."""

    def __init__(self, *args: str, timeout: float = 30.0) -> None:
        cmd = [sys.executable, "-m", "deploy.cli", "rig", "emulate", *args]
        self.proc = subprocess.Popen(cmd, cwd=REPO_ROOT, stdout=subprocess.PIPE, text=True)
        self.lines: queue.Queue[str] = queue.Queue()
        threading.Thread(target=self._pump, daemon=True).start()
        self.serial = self.wait_line("serial: ", timeout).removeprefix("serial: ")
        self.returncode: int | None = None

    def wait_line(self, prefix: str, timeout: float) -> str:
        """The next announced line starting with ``prefix``; raises ``TimeoutError`` after ``timeout``."""
        deadline = time.monotonic() + timeout
        while (left := deadline - time.monotonic()) > 0:
            try:
                line = self.lines.get(timeout=left)
            except queue.Empty:
                break
            if line.startswith(prefix):
                return line
        raise TimeoutError(f"emulator did not announce {prefix!r} in {timeout} s")

    def __enter__(self) -> EmulatorProcess:
        return self

    def __exit__(self, *exc: object) -> None:
        self.proc.send_signal(signal.SIGINT)
        self.returncode = self.proc.wait(timeout=10.0)

    def _pump(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            self.lines.put(line.rstrip("\n"))
