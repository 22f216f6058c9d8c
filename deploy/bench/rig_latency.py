"""Latency benchmark against the emulator: mocap frame in -> PPM frame out, and the 5 Hz loop jitter.

``python -m deploy.bench.rig_latency [--steps N]`` runs ``tether rig emulate`` in a child process (real pty,
real firmware core, real UDP), flies a local policy through :class:`RigEnv` on it and prints p50/p99 of:

- in -> out: a mocap datagram's arrival at the laptop to the PPM command frame computed from it being
  written to the serial port (the frame waits in the observation, then policy, safety layer, write);
- mocap age: how old that frame already was when the observation was taken (the 100 Hz sampling phase);
- obs -> out: observation to the write (inference and safety layer);
- jitter: ``|interval - period|`` between consecutive steps' command frames;
- overrun: how late each step's tick came (``RigEnv``'s ``overrun_s``; the unit tests check only that
  the fixed-rate clock reports and re-bases it, on a manual clock);
- e-stop: after the flight, ``--stops`` episodes each stopped by a stop file written at a random moment of
  a step (what ``tether rig stop`` does): stop -> idle out (the first idle command frame written to the
  serial port: the link's guard polls the e-stop every keepalive period) and stop -> episode end (the step
  in flight returns, truncated on ``estop``, at its period's tick). The unit tests check both on a manual
  clock (``test_hw_link_guard.py``, ``test_hw_rig_env_clock.py``); these are their wall figures.
"""

from __future__ import annotations

import argparse
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import torch

from actors.policy import LocalPolicy
from hardware_actor.emulator.service import EmulatorProcess
from hardware_actor.estop import EStop, clear_stop, default_stop_file, request_stop
from hardware_actor.mocap.udp_source import Received, UdpMocapSource
from hardware_actor.rig_env import RigEnv
from hardware_actor.ros_bridge.launch import free_port
from hardware_actor.serial_link import SerialLink
from hardware_actor.serial_protocol import TYPE_COMMAND, CommandFrame, FrameDecoder
from hardware_actor.session import RigPorts, firmware_library, open_rig

if TYPE_CHECKING:
    from _typeshed import ReadableBuffer  # what pyserial's stubs say a port's write takes

ENV_ID = "tether/MAV-StringClimb-v0"
GOALS_MS = {"in -> out": 10.0, "jitter": 2.0, "estop -> idle out": 20.0, "estop -> episode end": 200.0}


@dataclass
class Samples:
    """Per-step timings in seconds (``written``: monotonic write time of each step's command frame)."""

    in_out: list[float] = field(default_factory=list)
    age: list[float] = field(default_factory=list)
    obs_out: list[float] = field(default_factory=list)
    written: list[float] = field(default_factory=list)
    overrun: list[float] = field(default_factory=list)
    stop_idle: list[float] = field(default_factory=list)
    stop_end: list[float] = field(default_factory=list)


class _Taps:
    """Remembers the mocap frame each ``latest()`` returned, when each step's command frame was written
    (``writes``) and when each frame of any writer (the guard's keepalives too) reached the port
    (``frames``: time, PPM)."""

    def __init__(self, mocap: UdpMocapSource, link: SerialLink) -> None:
        self.frame: Received | None = None
        self.writes: list[float] = []
        self.frames: list[tuple[float, tuple[int, int, int, int]]] = []
        self._decoder = FrameDecoder(accept=frozenset({TYPE_COMMAND}))
        self._latest, self._command, self._write = mocap.latest, link.command, link.port.write
        mocap.latest, link.command = self.latest, self.command  # type: ignore[method-assign]
        link.port.write = self.write  # type: ignore[method-assign]

    def write(self, data: ReadableBuffer) -> int | None:
        n = self._write(data)
        t = time.monotonic()
        self.frames += [(t, f.ppm) for f in self._decoder.feed(bytes(data)) if isinstance(f, CommandFrame)]
        return n

    def latest(self) -> Received | None:
        self.frame = self._latest()
        return self.frame

    def command(self, ppm: tuple[int, int, int, int]) -> int:
        seq = self._command(ppm)
        self.writes.append(time.monotonic())
        return seq


def _stop_once(
    env: RigEnv, taps: _Taps, policy: LocalPolicy, stop_file: Path, rng: np.random.Generator, out: Samples
) -> None:
    """One episode stopped by ``stop_file``, written at a random moment of its second step; appends the
    stop's figures to ``out`` (none if another trip ended the episode first)."""
    obs, _ = env.reset()
    obs, *_ = env.step(policy.act(obs[None])[0])
    stopped: list[float] = []

    def stop() -> None:
        stopped.append(time.monotonic())
        request_stop(stop_file, "rig latency bench")

    timer = threading.Timer(rng.uniform(0.0, env.period), stop)
    timer.start()  # it fires inside the step that starts now
    done = False
    info: dict[str, Any] = {}
    while not done:
        obs, _, terminated, truncated, info = env.step(policy.act(obs[None])[0])
        done = terminated or truncated
    ended = time.monotonic()
    timer.join()  # (a trip that came first: the stop still lands, and is cleared before the next episode)
    clear_stop(stop_file)
    if stopped and info["safety"] == "estop":
        idle_at = next(t for t, ppm in taps.frames if t >= stopped[0] and ppm == env.serial.idle)
        out.stop_idle.append(idle_at - stopped[0])
        out.stop_end.append(ended - stopped[0])


def _fly(steps: int, stops: int, seed: int, firmware_lib: Path) -> tuple[Samples, float]:
    port = free_port()
    emulate = ("--mocap-port", str(port), "--seed", str(seed), "--firmware-lib", str(firmware_lib))
    operator = EStop(default_stop_file())  # `tether rig stop` stops the bench too
    with tempfile.TemporaryDirectory(prefix="tether-rig-latency-") as tmp:
        stop_file = Path(tmp) / "STOP"
        bench_stop = EStop(stop_file)
        with EmulatorProcess(*emulate) as emu, open_rig(
            RigPorts(serial=emu.serial, mocap_port=port), ENV_ID, lambda: operator() or bench_stop(),
            confirm=lambda: True,
        ) as rig:  # fmt: skip
            env = rig.env
            taps, policy, out = _Taps(env.mocap, env.serial), LocalPolicy(23, 4, (256, 256)), Samples()
            obs, _ = env.reset()
            while len(out.written) < steps:
                frame, observed, sent = taps.frame, env._deadline, len(taps.writes)  # obs taken at that tick
                action = policy.act(obs[None])[0]
                obs, _, terminated, truncated, info = env.step(action)
                out.overrun.append(info["overrun_s"])
                if frame is not None:
                    t = taps.writes[sent]  # this step's command (a trip may add an idle frame after it)
                    out.in_out.append(t - frame.received_at)
                    out.age.append(observed - frame.received_at)
                    out.obs_out.append(t - observed)
                    out.written.append(t)
                if terminated or truncated:
                    obs, _ = env.reset()
                    out.written.append(float("nan"))  # no interval across an episode boundary
            rng = np.random.default_rng(seed)
            for _ in range(stops):
                _stop_once(env, taps, policy, stop_file, rng, out)
            return out, env.period


def table(samples: Samples, period: float) -> str:
    """The figures as a Markdown table (milliseconds)."""
    jitter = np.abs(np.diff(samples.written) - period)
    rows = {
        "in -> out": samples.in_out,
        "mocap age": samples.age,
        "obs -> out": samples.obs_out,
        "jitter": jitter[np.isfinite(jitter)],
        "overrun": samples.overrun,
        "estop -> idle out": samples.stop_idle,
        "estop -> episode end": samples.stop_end,
    }
    lines = ["| measure | n | p50 ms | p99 ms | goal p99 ms |", "|---|---|---|---|---|"]
    for name, values in rows.items():
        ms = 1000.0 * np.asarray(values)
        goal = f"<= {GOALS_MS[name]:g}" if name in GOALS_MS else ""
        p50, p99 = (f"{np.percentile(ms, q):.2f}" for q in (50, 99)) if ms.size else ("-", "-")
        lines.append(f"| {name} | {ms.size} | {p50} | {p99} | {goal} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    """Run the benchmark on the emulator and print the table."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=150, help="control steps to time (5 Hz: 30 s)")
    p.add_argument("--stops", type=int, default=10, help="episodes ended by the e-stop, timed")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--firmware-lib", type=Path)
    args = p.parse_args(argv)
    torch.set_num_threads(1)  # as the rig actor does: inference must not fight the I/O threads
    samples, period = _fly(args.steps, args.stops, args.seed, firmware_library(args.firmware_lib))
    print(table(samples, period))


if __name__ == "__main__":
    main()
