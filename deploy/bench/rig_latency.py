"""Latency benchmark against the emulator: mocap frame in -> PPM frame out, and the 5 Hz loop jitter.

``python -m deploy.bench.rig_latency [--steps N]`` runs ``tether rig emulate`` in a child process (real pty,
real firmware core, real UDP), flies a local policy through :class:`RigEnv` on it and prints p50/p99 of:

- in -> out: a mocap datagram's arrival at the laptop to the PPM command frame computed from it being
  written to the serial port (the frame waits in the observation, then policy, safety layer, write);
- mocap age: how old that frame already was when the observation was taken (the 100 Hz sampling phase);
- obs -> out: observation to the write (inference and safety layer);
- jitter: ``|interval - period|`` between consecutive steps' command frames;
- overrun: how late each step's tick came (``RigEnv``'s ``overrun_s``; the unit tests check only that
  the fixed-rate clock reports and re-bases it, on a manual clock).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from actors.policy import LocalPolicy
from hardware_actor.emulator.service import EmulatorProcess
from hardware_actor.estop import EStop, default_stop_file
from hardware_actor.mocap.udp_source import Received, UdpMocapSource
from hardware_actor.ros_bridge.launch import free_port
from hardware_actor.serial_link import SerialLink
from hardware_actor.session import RigPorts, firmware_library, open_rig

ENV_ID = "tether/MAV-StringClimb-v0"
GOALS_MS = {"in -> out": 10.0, "jitter": 2.0}


@dataclass
class Samples:
    """Per-step timings in seconds (``written``: monotonic write time of each step's command frame)."""

    in_out: list[float] = field(default_factory=list)
    age: list[float] = field(default_factory=list)
    obs_out: list[float] = field(default_factory=list)
    written: list[float] = field(default_factory=list)
    overrun: list[float] = field(default_factory=list)


class _Taps:
    """Remembers the mocap frame each ``latest()`` returned and when each command frame was written."""

    def __init__(self, mocap: UdpMocapSource, link: SerialLink) -> None:
        self.frame: Received | None = None
        self.writes: list[float] = []
        self._latest, self._command = mocap.latest, link.command
        mocap.latest, link.command = self.latest, self.command  # type: ignore[method-assign]

    def latest(self) -> Received | None:
        self.frame = self._latest()
        return self.frame

    def command(self, ppm: tuple[int, int, int, int]) -> int:
        seq = self._command(ppm)
        self.writes.append(time.monotonic())
        return seq


def _fly(steps: int, seed: int, firmware_lib: Path) -> tuple[Samples, float]:
    port = free_port()
    emulate = ("--mocap-port", str(port), "--seed", str(seed), "--firmware-lib", str(firmware_lib))
    with EmulatorProcess(*emulate) as emu, open_rig(
        RigPorts(serial=emu.serial, mocap_port=port), ENV_ID, EStop(default_stop_file()), confirm=lambda: True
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
    }
    lines = ["| measure | n | p50 ms | p99 ms | goal p99 ms |", "|---|---|---|---|---|"]
    for name, values in rows.items():
        ms = 1000.0 * np.asarray(values)
        goal = f"<= {GOALS_MS[name]:g}" if name in GOALS_MS else ""
        lines.append(
            f"| {name} | {ms.size} | {np.percentile(ms, 50):.2f} | {np.percentile(ms, 99):.2f} | {goal} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    """Run the benchmark on the emulator and print the table."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=150, help="control steps to time (5 Hz: 30 s)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--firmware-lib", type=Path)
    args = p.parse_args(argv)
    torch.set_num_threads(1)  # as the rig actor does: inference must not fight the I/O threads
    samples, period = _fly(args.steps, args.seed, firmware_library(args.firmware_lib))
    print(table(samples, period))


if __name__ == "__main__":
    main()
