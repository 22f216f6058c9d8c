"""The fault matrix's link rows: serial frames lost, the cable cut, the mocap stream stopped or one
datagram from the future."""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Callable
from pathlib import Path

from deploy.rig.faults.flight import (
    STEPS,
    Row,
    check_trace,
    describe,
    emulated,
    fly,
)
from hardware_actor.mocap.wire import MocapFrame, encode


def frames_dropped(n: int) -> Callable[[Path, Path], Row]:
    """``n`` command frames in a row lost on the serial line mid-episode."""

    def row(lib: Path, tmp: Path) -> Row:
        with emulated(lib) as rig:
            assert rig.emulator is not None
            arduino = rig.emulator.arduino
            reports = fly(rig, tmp / "spool", hooks={6: lambda: arduino.lose_frames(n)})
            time.sleep(0.1)
            violations, failsafe = check_trace(list(arduino.trace))
            lost = arduino.frames_lost
        ok = reports[0].steps == STEPS and reports[0].safety is None and not failsafe and not violations
        return Row(
            f"{n} serial frame{'s' if n > 1 else ''} dropped in a row",
            "no trip: the 50 Hz keepalive covers it; episode completes; PPM inside the envelope",
            describe(reports, violations, failsafe, lost=lost),
            ok and lost == n,
            {"reports": reports, "violations": violations, "failsafe": failsafe, "frames_lost": lost},
        )

    return row


def cable_cut(lib: Path, tmp: Path) -> Row:
    """The serial cable pulled for 0.6 s mid-episode, then plugged back; a second episode after it."""
    with emulated(lib) as rig:
        assert rig.emulator is not None
        arduino, clock = rig.emulator.arduino, rig.emulator.clock

        def cut() -> None:
            arduino.cut.set()
            threading.Timer(clock.wall(0.6), arduino.cut.clear).start()

        reports = fly(rig, tmp / "spool", episodes=2, hooks={6: cut})
        time.sleep(0.1)
        violations, failsafe = check_trace(list(arduino.trace))
        faults = dict(rig.env.serial.faults)
    first, second = reports
    ok = first.safety == "telemetry_lost" and not first.terminated and failsafe and not violations
    ok = ok and second.steps == STEPS and second.safety is None
    return Row(
        "serial cable cut 0.6 s, then restored",
        "the laptop trips on the telemetry silence (truncated), the firmware fails safe at 300 ms; the next "
        "episode re-arms from idle and completes",
        describe(reports, violations, failsafe, link_faults=faults),
        ok,
        {"reports": reports, "violations": violations, "failsafe": failsafe, "link_faults": faults},
    )


def mocap_stopped(lib: Path, tmp: Path) -> Row:
    """The Vicon stops streaming mid-episode."""
    with emulated(lib) as rig:
        assert rig.emulator is not None
        emu = rig.emulator
        reports = fly(rig, tmp / "spool", hooks={6: emu.pause_mocap.set})
        time.sleep(0.1)
        violations, failsafe = check_trace(list(emu.arduino.trace))
    r = reports[0]
    ok = r.safety == "stale_mocap" and not r.terminated and r.steps < STEPS and not violations
    return Row(
        "mocap stopped",
        "stale_mocap trip within 100 ms + one period: idle, truncated (the critic bootstraps)",
        describe(reports, violations, failsafe),
        ok,
        {"reports": reports, "violations": violations, "failsafe": failsafe},
    )


def future_datagram(lib: Path, tmp: Path) -> Row:
    """One mocap datagram stamped 1000 s in the future (a replayed or mis-clocked sender) mid-episode."""
    with emulated(lib) as rig:
        assert rig.emulator is not None
        mocap = rig.env.mocap

        def inject() -> None:
            latest = mocap.latest()
            assert latest is not None
            frame = MocapFrame(10**9, latest.frame.stamp + 1000.0, latest.frame.values)
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
                sock.sendto(encode(frame), mocap.address)

        reports = fly(rig, tmp / "spool", hooks={6: inject})
        time.sleep(0.1)
        violations, failsafe = check_trace(list(rig.emulator.arduino.trace))
        jumps = mocap.dropped["clock_jump"]
    r = reports[0]
    ok = r.steps == STEPS and r.safety is None and jumps == 1 and not violations and not failsafe
    return Row(
        "one future-stamped mocap datagram",
        "the datagram is dropped (clock_jump), the stream is not locked out; the episode completes",
        describe(reports, violations, failsafe, clock_jumps=jumps),
        ok,
        {"reports": reports, "violations": violations, "clock_jump": jumps},
    )
