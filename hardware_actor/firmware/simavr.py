"""Run the real firmware ELF on simavr (``harness/harness.c``, ``make simavr``) and decode what it did.

The harness simulates an ATmega328P at 16 MHz from power-on: a script of timed events goes in (bytes to
the UART, a hung main loop), and every PB1 (PPM) level change, UART TX byte, watchdog reset and the end
come out, stamped in simulated microseconds. :func:`run` drives it; :meth:`SimRun.ppm_frames` and
:meth:`SimRun.telemetry` turn the raw observations into PPM frames and telemetry frames.
"""

from __future__ import annotations

import bisect
import subprocess
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from hardware_actor.serial_protocol import FRAME_LEN, TYPE_TELEMETRY, FrameDecoder, Telemetry

BYTE_US = 1e6 * 10 / 115200  # one 8N1 byte at 115200 baud, as the harness paces them
SYNC_GAP_US = 3000.0  # a rising-to-rising interval longer than any channel (1900 us) ends a PPM frame
PPM_PULSES = 5  # four channels, then the pulse that ends the last one


@dataclass(frozen=True)
class Send:
    """Bytes the laptop sends, starting at ``t_us`` (one byte per :data:`BYTE_US` after that)."""

    t_us: float
    data: bytes


@dataclass(frozen=True)
class Hang:
    """Hang the main loop at ``t_us`` (interrupts stay enabled)."""

    t_us: float


Event = Send | Hang


@dataclass(frozen=True)
class Edge:
    """PB1 changed to ``level`` at ``t_us``."""

    t_us: float
    level: int


@dataclass(frozen=True)
class Byte:
    """A UART byte at ``t_us``: written to UDR0 (tx), or lost because the receiver was off (drops)."""

    t_us: float
    value: int


@dataclass(frozen=True)
class PpmFrame:
    """One PPM frame: ``t_us`` its first rising edge; ``widths_us`` rising edge to rising edge per channel;
    ``pulses_us`` the high time of its five pulses; ``period_us`` to the next frame's first rising edge
    (None for the last frame before a reset or the end of the run)."""

    t_us: float
    widths_us: tuple[float, float, float, float]
    pulses_us: tuple[float, ...]
    period_us: float | None


@dataclass(frozen=True)
class TelemetryAt:
    """A telemetry frame whose first byte the firmware wrote to UDR0 at ``t_us``."""

    t_us: float
    telemetry: Telemetry


@dataclass(frozen=True)
class SimRun:
    """Everything one harness run observed, in time order."""

    edges: tuple[Edge, ...]
    tx: tuple[Byte, ...]
    drops: tuple[Byte, ...]
    hangs: tuple[float, ...]
    resets: tuple[float, ...]
    end_us: float

    def ppm_frames(self) -> list[PpmFrame]:
        """The complete PPM frames on PB1 (see :func:`ppm_frames`)."""
        return ppm_frames(self.edges, self.resets)

    def telemetry(self) -> list[TelemetryAt]:
        """The valid telemetry frames in the TX bytes (see :func:`telemetry_frames`)."""
        return telemetry_frames(self.tx)


def script(events: Iterable[Event], end_us: float) -> str:
    """The harness's stdin for ``events`` (sorted by time) and a run ending at ``end_us``."""
    lines = []
    for ev in sorted(events, key=lambda e: e.t_us):
        if isinstance(ev, Send):
            lines.append(f"send {ev.t_us:.4f} {ev.data.hex()}")
        else:
            lines.append(f"hang {ev.t_us:.4f}")
    lines.append(f"end {end_us:.4f}")
    return "\n".join(lines) + "\n"


def parse(text: str) -> SimRun:
    """Parse the harness's stdout; raises ``ValueError`` on an unknown line or a run that did not end."""
    edges: list[Edge] = []
    tx: list[Byte] = []
    drops: list[Byte] = []
    hangs: list[float] = []
    resets: list[float] = []
    end_us: float | None = None
    for line in text.splitlines():
        kind, t, *rest = line.split()
        t_us = float(t)
        if kind == "edge":
            edges.append(Edge(t_us, int(rest[0])))
        elif kind in ("tx", "drop"):
            (tx if kind == "tx" else drops).append(Byte(t_us, int(rest[0], 16)))
        elif kind == "hang":
            hangs.append(t_us)
        elif kind == "reset":
            resets.append(t_us)
        elif kind == "end":
            end_us = t_us
        else:
            raise ValueError(f"unknown harness line {line!r}")
    if end_us is None:
        raise ValueError("the harness output has no end line")
    return SimRun(tuple(edges), tuple(tx), tuple(drops), tuple(hangs), tuple(resets), end_us)


def run(harness: Path, elf: Path, events: Sequence[Event], end_us: float, timeout_s: float = 120.0) -> SimRun:
    """Simulate ``elf`` from power-on to ``end_us`` with ``events``; raises ``RuntimeError`` (with the
    harness's stderr) if it fails and ``subprocess.TimeoutExpired`` after ``timeout_s`` wall seconds."""
    done = subprocess.run(
        [str(harness), str(elf)],
        input=script(events, end_us),
        capture_output=True,
        text=True,
        timeout=timeout_s,
        check=False,
    )
    if done.returncode != 0:
        raise RuntimeError(f"{harness.name} exited {done.returncode}: {done.stderr.strip()}")
    return parse(done.stdout)


def ppm_frames(edges: Sequence[Edge], resets: Sequence[float] = ()) -> list[PpmFrame]:
    """Group PB1 pulses into frames: five pulses, then a sync gap (> :data:`SYNC_GAP_US` rising edge to
    rising edge). A reset starts a new train; a frame cut short by one, or by the end of the run, is
    dropped, and the frame before it has no period."""
    segments: list[list[Edge]] = [[] for _ in range(len(resets) + 1)]
    for edge in edges:  # the harness's low edge at a reset's own time belongs to the train after it
        segments[bisect.bisect_right(resets, edge.t_us)].append(edge)
    frames: list[PpmFrame] = []
    for segment in segments:
        pulses: list[tuple[float, float]] = []  # (rise, fall)
        rise: float | None = None
        for edge in segment:
            if edge.level:
                rise = edge.t_us
            elif rise is not None:
                pulses.append((rise, edge.t_us))
                rise = None
        groups: list[list[tuple[float, float]]] = []
        for pulse in pulses:
            if not groups or pulse[0] - groups[-1][-1][0] > SYNC_GAP_US:
                groups.append([])
            groups[-1].append(pulse)
        for i, group in enumerate(groups):
            if len(group) != PPM_PULSES:
                continue
            rises = [r for r, _ in group]
            widths = (rises[1] - rises[0], rises[2] - rises[1], rises[3] - rises[2], rises[4] - rises[3])
            period = groups[i + 1][0][0] - rises[0] if i + 1 < len(groups) else None
            frames.append(PpmFrame(rises[0], widths, tuple(f - r for r, f in group), period))
    return frames


def telemetry_frames(tx: Sequence[Byte]) -> list[TelemetryAt]:
    """Decode the TX bytes with :class:`FrameDecoder`; each frame is stamped with its first byte's time."""
    decoder = FrameDecoder(accept=frozenset({TYPE_TELEMETRY}))
    size = FRAME_LEN[TYPE_TELEMETRY]
    out: list[TelemetryAt] = []
    for i, byte in enumerate(tx):
        for frame in decoder.feed(bytes([byte.value])):
            assert isinstance(frame, Telemetry)
            out.append(TelemetryAt(tx[i - size + 1].t_us, frame))
    return out
