"""The real firmware ELF on simavr's ATmega328P: PPM timing on PB1, the 300 ms failsafe and its latch,
sequence numbers, and the hardware watchdog against a hung main loop. Simulated time only."""

from __future__ import annotations

import random
import re
import subprocess
from collections.abc import Callable, Sequence
from pathlib import Path

import pytest

from hardware_actor.firmware import simavr as sim
from hardware_actor.serial_protocol import FLAG_EVER_VALID, FLAG_FAILSAFE, FLAG_WDT_RESET, encode_command

pytestmark = pytest.mark.firmware
FAILSAFE = (1100, 1100, 1500, 1500)
POSE = (1234, 1876, 1421, 1650)
POSE2 = (1600, 1300, 1700, 1200)
FIRST_US = 5_000  # the first frame: the UART receiver is on ~0.1 ms after power-on
PERIOD_US = 20_000  # the laptop's command period in these runs
# Timer1's compare-output unit drives OC1A (PB1) at the match itself, so no interrupt latency moves an edge;
# what is left is simavr's stamp, the end of the instruction during which the match fell (<= 0.25 us).
WIDTH_TOL_US = 1.0
WDT_PERIOD_US = 64_000  # WDTO_60MS: 8K cycles of the 128 kHz watchdog oscillator, as simavr models it

Simulate = Callable[[Sequence[sim.Event], float], sim.SimRun]


@pytest.fixture(scope="module")
def simulate(simavr_harness: Path) -> Simulate:
    elf = simavr_harness.parent / "rig_firmware.elf"
    return lambda events, end_us: sim.run(simavr_harness, elf, events, end_us)


def commands(start_us: float, seqs: Sequence[int], ppm: tuple[int, ...]) -> list[sim.Send]:
    """One command frame per ``PERIOD_US`` from ``start_us``."""
    return [sim.Send(start_us + i * PERIOD_US, encode_command(s, ppm)) for i, s in enumerate(seqs)]


def is_pose(frame: sim.PpmFrame, ppm: tuple[int, ...]) -> bool:
    return all(abs(w - c) <= WIDTH_TOL_US for w, c in zip(frame.widths_us, ppm, strict=True))


def reply_to(run: sim.SimRun, seq: int) -> sim.TelemetryAt:
    """The first telemetry that reports ``seq`` as the last applied one: the reply to that frame."""
    return next(t for t in run.telemetry() if t.telemetry.last_seq == seq)


def state_after(run: sim.SimRun, send: sim.Send) -> sim.TelemetryAt:
    """The last telemetry within one command period after ``send``: the state that frame left."""
    return [t for t in run.telemetry() if send.t_us < t.t_us < send.t_us + PERIOD_US][-1]


def assert_ppm_follows_telemetry(run: sim.SimRun) -> None:
    """Every PPM frame carries the pose the last telemetry before it reported (failsafe before any):
    the firmware publishes a new schedule before it reports it, and the ISR takes it at a frame start."""
    telemetry = run.telemetry()
    for frame in run.ppm_frames():
        before = [t.telemetry.ppm for t in telemetry if t.t_us < frame.t_us]
        want = before[-1] if before else FAILSAFE
        assert is_pose(frame, want), (frame, want)


def test_ppm_train_is_22_5_ms_frames_of_the_commanded_widths(simulate: Simulate) -> None:
    arm_us = 100_000  # 100 ms of boot first: five frames at the failsafe pose
    events = [
        sim.Send(arm_us, encode_command(1, FAILSAFE)),
        *commands(arm_us + PERIOD_US, range(2, 30), POSE),
    ]
    run = simulate(events, arm_us + 30 * PERIOD_US)
    frames = run.ppm_frames()
    assert not run.resets and not run.drops
    boot = [f for f in frames if f.t_us < arm_us]
    assert len(boot) == 5 and all(is_pose(f, FAILSAFE) for f in boot)
    assert boot[0].t_us < 1_000  # Timer1 starts its first frame 0.5 ms after main sets it up
    flying = [f for f in frames if f.t_us > reply_to(run, 2).t_us]
    assert len(flying) >= 20
    errors = [abs(w - c) for f in flying for w, c in zip(f.widths_us, POSE, strict=True)]
    assert max(errors) <= WIDTH_TOL_US, max(errors)
    periods = [f.period_us for f in frames if f.period_us is not None]
    assert len(periods) >= len(frames) - 1 and all(abs(p - 22_500) <= WIDTH_TOL_US for p in periods), periods
    assert all(abs(p - 300) <= WIDTH_TOL_US for f in frames for p in f.pulses_us)
    assert_ppm_follows_telemetry(run)


def test_failsafe_after_300_ms_without_a_frame(simulate: Simulate) -> None:
    events = [
        sim.Send(FIRST_US, encode_command(1, FAILSAFE)),
        *commands(FIRST_US + PERIOD_US, range(2, 12), POSE),
    ]
    run = simulate(events, 600_000)
    last_us = reply_to(run, 11).t_us  # the last applied frame, as the firmware reported it
    after = [f for f in run.ppm_frames() if f.t_us > last_us]
    first_failsafe = next(f for f in after if is_pose(f, FAILSAFE))
    assert all(is_pose(f, POSE) for f in after if f.t_us < first_failsafe.t_us)
    # the watchdog expires at 300 ms (1 ms clock); the PPM ISR takes the new schedule at a frame start
    assert 299_000 <= first_failsafe.t_us - last_us <= 325_000, first_failsafe.t_us - last_us
    later = [t for t in run.telemetry() if t.t_us > last_us]
    reported = next(t for t in later if t.telemetry.failsafe)
    assert 299_000 <= reported.t_us - last_us <= 303_000, reported.t_us - last_us
    assert reported.telemetry.ppm == FAILSAFE and reported.telemetry.last_seq == 11
    assert reported.telemetry.flags == FLAG_FAILSAFE | FLAG_EVER_VALID
    assert not any(t.telemetry.failsafe for t in later if t.t_us < reported.t_us)
    assert_ppm_follows_telemetry(run)


def test_failsafe_is_latched_until_a_frame_at_the_failsafe_pose(simulate: Simulate) -> None:
    refused = commands(400_000, range(3, 9), POSE2)  # newer seqs, but not the re-arm pose
    rearm = sim.Send(520_000, encode_command(2, FAILSAFE))  # any seq re-arms, even an old one
    resume = sim.Send(540_000, encode_command(3, POSE2))
    events = [sim.Send(FIRST_US, encode_command(1, FAILSAFE)), sim.Send(25_000, encode_command(2, POSE))]
    run = simulate([*events, *refused, rearm, resume], 650_000)
    for n, send in enumerate(refused, start=1):
        t = state_after(run, send).telemetry
        assert (t.refused, t.failsafe, t.ppm, t.last_seq) == (n, True, FAILSAFE, 2)
    frames = run.ppm_frames()
    assert all(is_pose(f, FAILSAFE) for f in frames if 350_000 < f.t_us < rearm.t_us)
    t = state_after(run, rearm).telemetry
    assert (t.refused, t.failsafe, t.ppm, t.last_seq) == (len(refused), False, FAILSAFE, 2)
    t = state_after(run, resume).telemetry
    assert (t.refused, t.failsafe, t.ppm, t.last_seq) == (len(refused), False, POSE2, 3)
    assert [is_pose(f, POSE2) for f in frames if f.t_us > state_after(run, resume).t_us] == [True] * 4
    assert_ppm_follows_telemetry(run)


def test_only_newer_sequence_numbers_apply_when_armed(simulate: Simulate) -> None:
    poses = [(1200 + 50 * i, 1300, 1400, 1500 + 50 * i) for i in range(6)]
    seqs = [0xFFFF, 0xFFFF, 0xFFFD, 0x0000, 0x8000, 0x0001]  # new, equal, older, wrapped, half-way, new
    sends = [
        sim.Send(FIRST_US + (i + 1) * PERIOD_US, encode_command(q, p))
        for i, (q, p) in enumerate(zip(seqs, poses, strict=True))
    ]
    run = simulate([sim.Send(FIRST_US, encode_command(0xFFFE, FAILSAFE)), *sends], sends[-1].t_us + 50_000)
    got = [(state_after(run, s).telemetry.last_seq, state_after(run, s).telemetry.refused) for s in sends]
    assert got == [(0xFFFF, 0), (0xFFFF, 1), (0xFFFF, 2), (0x0000, 2), (0x0000, 3), (0x0001, 3)]
    applied = [state_after(run, s).telemetry.ppm for s in sends]
    assert applied == [poses[0], poses[0], poses[0], poses[3], poses[3], poses[5]]
    assert not any(t.telemetry.failsafe for t in run.telemetry() if t.t_us > FIRST_US + 2_000)
    assert_ppm_follows_telemetry(run)


def test_stop_program_is_an_rjmp_to_itself(firmware_build: Path) -> None:
    """The harness's hang jumps to __stop_program: avr-libc's `rjmp .`, which leaves SREG.I alone."""
    elf = firmware_build / "rig_firmware.elf"
    dump = subprocess.run(["avr-objdump", "-d", str(elf)], capture_output=True, text=True, check=True).stdout
    m = re.search(r"^([0-9a-f]+) <__stop_program>:\n\s+([0-9a-f]+):\s+ff cf\s+rjmp\s+\.-2\s", dump, re.M)
    assert m is not None and int(m[1], 16) == int(m[2], 16)


def test_a_hung_main_loop_is_reset_by_the_hardware_watchdog(simulate: Simulate) -> None:
    hang_us, rearm_us = 200_000, 420_000
    events = [
        sim.Send(FIRST_US, encode_command(1, FAILSAFE)),
        *commands(FIRST_US + PERIOD_US, range(2, 22), POSE),
    ]
    events += [sim.Hang(hang_us), sim.Send(rearm_us, encode_command(1, FAILSAFE))]
    run = simulate(events, 500_000)
    assert len(run.hangs) == 1 and len(run.resets) == 1
    hang, reset = run.hangs[0], run.resets[0]
    assert hang_us <= hang < hang_us + 100  # the next instruction outside an ISR
    assert WDT_PERIOD_US - 3_000 <= reset - hang <= WDT_PERIOD_US, reset - hang  # last wdr: one loop before
    frames, telemetry = run.ppm_frames(), run.telemetry()
    hung = [f for f in frames if hang < f.t_us < reset]
    assert len(hung) >= 2 and all(is_pose(f, POSE) for f in hung)  # interrupts on: the PPM ISR went on
    assert not [t for t in telemetry if hang < t.t_us < reset]  # the main loop did not
    rebooted = [f for f in frames if f.t_us > reset]
    assert rebooted[0].t_us - reset < 1_000 and all(
        is_pose(f, FAILSAFE) for f in rebooted if f.t_us < rearm_us
    )
    first = next(t for t in telemetry if t.t_us > reset).telemetry
    assert first.flags == FLAG_FAILSAFE | FLAG_WDT_RESET and first.ppm == FAILSAFE and first.last_seq == 0
    assert first.refused >= 1  # the laptop's frames at POSE after the reboot: the latch holds
    rearmed = next(t for t in telemetry if t.t_us > rearm_us).telemetry
    assert rearmed.flags == FLAG_EVER_VALID | FLAG_WDT_RESET  # the boot cause stays reported
    assert not run.drops


def test_no_watchdog_reset_in_two_seconds_of_normal_operation(simulate: Simulate) -> None:
    n = 100
    events = [
        sim.Send(FIRST_US, encode_command(1, FAILSAFE)),
        *commands(FIRST_US + PERIOD_US, range(2, n + 2), POSE),
    ]
    run = simulate(events, FIRST_US + (n + 1) * PERIOD_US)
    assert not run.resets and not run.drops
    replies = {t.telemetry.last_seq for t in run.telemetry()}
    assert replies >= set(range(1, n + 2))  # every frame applied and answered
    last = run.telemetry()[-1].telemetry
    assert (last.flags, last.last_seq, last.refused, last.rejected, last.ppm) == (
        FLAG_EVER_VALID,
        n + 1,
        0,
        0,
        POSE,
    )
    assert_ppm_follows_telemetry(run)


def test_back_to_back_frames_at_line_rate_are_all_applied(simulate: Simulate) -> None:
    """~3 kB with no gap: more than simavr's 64-byte RX fifo takes (the harness waits on its XOFF) and the
    firmware's 64-byte ring buffer must absorb the bytes that arrive while it writes telemetry."""
    data = b"".join(encode_command(seq, FAILSAFE if seq == 1 else POSE) for seq in range(1, 200))
    run = simulate([sim.Send(FIRST_US, data)], FIRST_US + len(data) * 100 + 20_000)
    last = run.telemetry()[-1].telemetry
    assert (last.last_seq, last.rejected, last.refused, last.ppm) == (199, 0, 0, POSE)
    assert not run.drops and not run.resets


def test_ppm_edges_stay_exact_under_random_command_timing_and_byte_floods(simulate: Simulate) -> None:
    """Random poses at random times (0.05-30 ms apart), bursts of back-to-back frames and garbage floods
    keep the UART RX ISR, Timer0 and the main loop's cli sections busy at every phase of the PPM train:
    over >= 1000 frames every width, pulse and period stays within 1 us (setting PB1 in software from the
    Timer1 ISR, as the firmware once did, put widths 3.9 us off here)."""
    rng = random.Random(1)
    sent: list[tuple[float, tuple[int, ...]]] = []  # (send time, pose) of every command frame

    def command(t_us: float, seq: int) -> bytes:
        pose = tuple(rng.randint(1100, 1900) for _ in range(4))
        sent.append((t_us, pose))
        return encode_command(seq, pose)

    end_us = FIRST_US + 1_002 * 22_500.0
    events, t_us, seq = [sim.Send(FIRST_US, encode_command(1, FAILSAFE))], 25_000.0, 2
    while t_us < end_us - 30_000:
        kind = rng.random()
        if kind < 0.15:  # a burst of back-to-back frames
            n = rng.randint(2, 8)
            events.append(sim.Send(t_us, b"".join(command(t_us, seq + i) for i in range(n))))
            seq += n
        elif kind < 0.25:  # line noise: the parser hunts for a sync through it
            events.append(sim.Send(t_us, bytes(rng.randrange(256) for _ in range(rng.randint(10, 60)))))
        else:
            events.append(sim.Send(t_us, command(t_us, seq)))
            seq += 1
        t_us += rng.uniform(50.0, 30_000.0)
    run = simulate(events, end_us)
    assert not run.resets and not run.drops
    frames, telemetry = run.ppm_frames(), run.telemetry()
    assert len(frames) >= 1_000
    assert not any(t.telemetry.failsafe for t in telemetry if t.t_us > FIRST_US + 2_000)
    errors = []
    for frame in frames:
        # the pose it carries: the last one reported before it, or one sent in the 50 ms before it (a burst
        # applies several poses before one telemetry reports the last)
        before = [t.telemetry.ppm for t in telemetry if t.t_us < frame.t_us]
        poses = [before[-1] if before else FAILSAFE]
        poses += [pose for t, pose in sent if frame.t_us - 50_000 <= t <= frame.t_us]
        errors.append(
            min(max(abs(w - c) for w, c in zip(frame.widths_us, pose, strict=True)) for pose in poses)
        )
    assert max(errors) <= 1.0, max(errors)
    assert all(abs(p - 300) <= 1.0 for f in frames for p in f.pulses_us)
    periods = [f.period_us for f in frames if f.period_us is not None]
    assert len(periods) >= len(frames) - 1 and all(abs(p - 22_500) <= 1.0 for p in periods)
