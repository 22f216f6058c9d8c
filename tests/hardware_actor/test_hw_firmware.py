"""The firmware: it builds with avr-gcc, and its C core (via ctypes) agrees with the Python protocol."""

from __future__ import annotations

import random
import subprocess
from pathlib import Path

import pytest

from hardware_actor.firmware.host import FirmwareCore
from hardware_actor.serial_protocol import (
    COMMAND_PAYLOAD,
    CRC,
    SYNC,
    TYPE_COMMAND,
    FrameDecoder,
    Telemetry,
    crc16,
    encode_command,
)

pytestmark = pytest.mark.firmware
FAILSAFE = (1100, 1100, 1500, 1500)


def test_avr_build_fits_the_atmega328p(firmware_build: Path) -> None:
    elf = firmware_build / "rig_firmware.elf"
    hexfile = firmware_build / "rig_firmware.hex"
    assert hexfile.read_text().startswith(":") and hexfile.read_text().rstrip().endswith(":00000001FF")
    header = subprocess.run(["avr-objdump", "-f", str(elf)], capture_output=True, text=True, check=True)
    assert "elf32-avr" in header.stdout
    size = subprocess.run(["avr-size", str(elf)], capture_output=True, text=True, check=True).stdout
    text, data, bss = (int(v) for v in size.splitlines()[1].split()[:3])
    assert text + data <= 32 * 1024 - 512  # flash less the bootloader
    assert data + bss <= 2048  # SRAM


def test_crc_matches_python(firmware_lib: Path) -> None:
    core = FirmwareCore(firmware_lib)
    rng = random.Random(1)
    for n in (0, 1, 11, 200):
        data = bytes(rng.randrange(256) for _ in range(n))
        assert core.crc16(data) == crc16(data)
    assert crc16(b"123456789") == 0x29B1  # the CRC-16/CCITT-FALSE check value


def armed(firmware_lib: Path, seq: int = 1, now_ms: int = 0) -> FirmwareCore:
    """A core that booted (failsafe) and was re-armed by a frame at the failsafe pose."""
    core = FirmwareCore(firmware_lib)
    assert core.feed(encode_command(seq, FAILSAFE), now_ms) == 1 and not core.failsafe
    return core


def test_boot_is_failsafe_and_only_the_rearm_pose_leaves_it(firmware_lib: Path) -> None:
    core = FirmwareCore(firmware_lib)
    assert core.tick(0) and core.channels == FAILSAFE
    assert core.feed(encode_command(7, (1500, 1600, 1300, 1700)), now_ms=10) == 0  # not from failsafe
    assert core.tick(10) and core.channels == FAILSAFE and core.refused == 1
    assert core.feed(encode_command(8, FAILSAFE), now_ms=20) == 1  # the re-arm frame: any seq
    assert not core.tick(20) and core.last_seq == 8
    assert core.feed(encode_command(9, (1500, 1600, 1300, 1700)), now_ms=30) == 1
    assert core.channels == (1500, 1600, 1300, 1700) and core.last_seq == 9 and core.refused == 1


def test_watchdog_fails_safe_after_300_ms_and_latches_until_rearmed(firmware_lib: Path) -> None:
    core = armed(firmware_lib, now_ms=900)
    core.feed(encode_command(2, (1800, 1800, 1200, 1800)), now_ms=1000)
    assert not core.tick(1299)
    assert core.tick(1300) and core.channels == FAILSAFE
    telemetry = FrameDecoder().feed(core.telemetry())
    assert telemetry == [Telemetry(2, FAILSAFE, 0x03, 0, 0)]
    # the next valid frame does not end the failsafe: full -> idle -> full is what breaks gearboxes
    assert core.feed(encode_command(3, (1800, 1800, 1200, 1800)), now_ms=1400) == 0
    assert core.tick(1400) and core.channels == FAILSAFE and core.refused == 1
    assert FrameDecoder().feed(core.telemetry())[0].failsafe
    assert core.feed(encode_command(4, FAILSAFE), now_ms=1500) == 1  # re-armed at idle
    assert not core.tick(1500) and core.channels == FAILSAFE
    assert core.feed(encode_command(5, (1300, 1300, 1500, 1500)), now_ms=1600) == 1
    assert core.channels == (1300, 1300, 1500, 1500)


def test_an_almost_rearm_pose_does_not_rearm(firmware_lib: Path) -> None:
    core = FirmwareCore(firmware_lib)
    for i, near in enumerate([(1101, 1100, 1500, 1500), (1100, 1100, 1500, 1499)]):
        assert core.feed(encode_command(i + 1, near), now_ms=0) == 0
    assert core.failsafe and core.refused == 2


def test_watchdog_survives_clock_wraparound(firmware_lib: Path) -> None:
    core = armed(firmware_lib, now_ms=2**32 - 100)
    assert not core.tick(150)  # 250 ms later, after the 32-bit ms counter wrapped
    assert core.tick(200)


@pytest.mark.parametrize(
    ("last", "seq", "applies"),
    [
        (10, 11, True),
        (10, 10, False),  # a repeat
        (10, 9, False),  # stale or reordered
        (10, 10 + 0x7FFF, True),  # the furthest ahead that still counts as newer
        (10, 10 + 0x8000, False),  # half the ring away: older
        (0xFFFF, 0, True),  # wraps
        (0xFFF0, 0x0005, True),
        (0x0005, 0xFFF0, False),
    ],
)
def test_only_frames_newer_than_the_last_applied_apply(
    firmware_lib: Path, last: int, seq: int, applies: bool
) -> None:
    core = armed(firmware_lib, seq=last)
    applied = core.feed(encode_command(seq & 0xFFFF, (1200, 1200, 1500, 1500)), now_ms=10)
    assert applied == int(applies) and core.refused == int(not applies)
    assert core.last_seq == (seq & 0xFFFF if applies else last)
    assert core.channels == ((1200, 1200, 1500, 1500) if applies else FAILSAFE)


def test_bad_crc_and_out_of_range_are_rejected(firmware_lib: Path) -> None:
    core = FirmwareCore(firmware_lib)
    good = encode_command(3, FAILSAFE)
    corrupt = good[:6] + bytes([good[6] ^ 0x04]) + good[7:]
    body = bytes([TYPE_COMMAND]) + (4).to_bytes(2, "little") + COMMAND_PAYLOAD.pack(2000, 1500, 1500, 1500)
    out_of_range = SYNC + body + CRC.pack(crc16(body))
    assert core.feed(corrupt + out_of_range, now_ms=0) == 0
    assert core.rejected == 2 and core.tick(0)
    assert core.feed(b"\x00\xa5\xff" + good, now_ms=1) == 1 and core.last_seq == 3


def test_resync_finds_a_frame_that_starts_inside_a_bad_one(firmware_lib: Path) -> None:
    core, decoder = FirmwareCore(firmware_lib), FrameDecoder()
    good = encode_command(9, FAILSAFE)
    stream = good[:7] + good  # a truncated frame swallows the start of the next one
    assert core.feed(stream, now_ms=0) == 1 and core.last_seq == 9
    assert [f.seq for f in decoder.feed(stream)] == [9] and decoder.rejected == 1


def test_ppm_schedule_is_a_22_5_ms_train(firmware_lib: Path) -> None:
    core = armed(firmware_lib)
    core.feed(encode_command(2, (1100, 1900, 1500, 1234)), now_ms=0)
    slots = core.schedule()
    assert sum(slots) == 22500 and slots[0::2] == [300] * 5
    assert [slots[2 * i] + slots[2 * i + 1] for i in range(4)] == [1100, 1900, 1500, 1234]
    assert slots[-1] >= 4000  # the sync gap stays distinguishable from any channel


def _fuzzed_frames(rng: random.Random, n: int) -> list[bytes]:
    """Valid frames with 1..3 flipped bits (CRC-16 detects every such error), garbage and truncations."""
    out = []
    for i in range(n):
        frame = bytearray(encode_command(i, [rng.randrange(1100, 1901) for _ in range(4)]))
        kind = i % 4
        if kind == 0:
            out.append(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 20))))
            continue
        if kind == 3:
            out.append(bytes(frame[: rng.randrange(3, len(frame))]))
            continue
        for bit in rng.sample(range(2 * 8, len(frame) * 8), kind):
            frame[bit // 8] ^= 1 << (bit % 8)
        out.append(bytes(frame))
    return out


def test_100k_fuzzed_frames_no_corrupt_frame_is_accepted_and_c_and_python_agree(firmware_lib: Path) -> None:
    frames = _fuzzed_frames(random.Random(5), 100_000)
    stream = b"".join(frames)
    core, decoder = FirmwareCore(firmware_lib), FrameDecoder(accept=frozenset({TYPE_COMMAND}))
    accepted = decoder.feed(stream)
    applied = core.feed(stream, now_ms=0)  # from boot, latched: only the re-arm pose could apply
    assert applied + core.refused == len(accepted)
    assert decoder.rejected > 40_000 and core.rejected == decoder.rejected % 2**16  # u16 counter wraps
    # A truncated frame can be completed by the next bytes into a genuinely valid frame (CRC and all);
    # a bit-flipped one never is.
    assert len(accepted) < 20 and all(f.seq % 4 == 3 for f in accepted)
    good = encode_command(1, FAILSAFE)
    assert core.feed(good, now_ms=1) == 1 and decoder.feed(good)  # neither is wedged
