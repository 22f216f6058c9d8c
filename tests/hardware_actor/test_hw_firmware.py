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


def test_boot_is_failsafe_and_a_frame_applies(firmware_lib: Path) -> None:
    core = FirmwareCore(firmware_lib)
    assert core.tick(0) and core.channels == FAILSAFE
    assert core.feed(encode_command(7, (1500, 1600, 1300, 1700)), now_ms=10) == 1
    assert not core.tick(10)
    assert core.channels == (1500, 1600, 1300, 1700) and core.last_seq == 7


def test_watchdog_fails_safe_after_300_ms(firmware_lib: Path) -> None:
    core = FirmwareCore(firmware_lib)
    core.feed(encode_command(1, (1800, 1800, 1200, 1800)), now_ms=1000)
    assert not core.tick(1299)
    assert core.tick(1300) and core.channels == FAILSAFE
    telemetry = FrameDecoder().feed(core.telemetry())
    assert telemetry == [Telemetry(1, FAILSAFE, 0x03, 0)]
    core.feed(encode_command(2, (1200, 1200, 1500, 1500)), now_ms=1400)
    assert not core.tick(1400) and core.channels == (1200, 1200, 1500, 1500)


def test_watchdog_survives_clock_wraparound(firmware_lib: Path) -> None:
    core = FirmwareCore(firmware_lib)
    core.feed(encode_command(1, (1300,) * 4), now_ms=2**32 - 100)
    assert not core.tick(150)  # 250 ms later, after the 32-bit ms counter wrapped
    assert core.tick(200)


def test_bad_crc_and_out_of_range_are_rejected(firmware_lib: Path) -> None:
    core = FirmwareCore(firmware_lib)
    good = encode_command(3, (1500,) * 4)
    corrupt = good[:6] + bytes([good[6] ^ 0x04]) + good[7:]
    body = bytes([TYPE_COMMAND]) + (4).to_bytes(2, "little") + COMMAND_PAYLOAD.pack(2000, 1500, 1500, 1500)
    out_of_range = SYNC + body + CRC.pack(crc16(body))
    assert core.feed(corrupt + out_of_range, now_ms=0) == 0
    assert core.rejected == 2 and core.tick(0)
    assert core.feed(b"\x00\xa5\xff" + good, now_ms=1) == 1 and core.last_seq == 3


def test_resync_finds_a_frame_that_starts_inside_a_bad_one(firmware_lib: Path) -> None:
    core, decoder = FirmwareCore(firmware_lib), FrameDecoder()
    good = encode_command(9, (1400, 1500, 1600, 1700))
    stream = good[:7] + good  # a truncated frame swallows the start of the next one
    assert core.feed(stream, now_ms=0) == 1 and core.last_seq == 9
    assert [f.seq for f in decoder.feed(stream)] == [9] and decoder.rejected == 1


def test_ppm_schedule_is_a_22_5_ms_train(firmware_lib: Path) -> None:
    core = FirmwareCore(firmware_lib)
    core.feed(encode_command(1, (1100, 1900, 1500, 1234)), now_ms=0)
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
    assert core.feed(stream, now_ms=0) == len(accepted)
    assert decoder.rejected > 40_000 and core.rejected == decoder.rejected % 2**16  # u16 counter wraps
    # A truncated frame can be completed by the next bytes into a genuinely valid frame (CRC and all);
    # a bit-flipped one never is.
    assert len(accepted) < 20 and all(f.seq % 4 == 3 for f in accepted)
    good = encode_command(1, (1500,) * 4)
    assert core.feed(good + good, now_ms=1) >= 1 and decoder.feed(good)  # neither is wedged
