"""Build the firmware with its Makefile and drive the pure C core (``src/rig_core.c``) through ctypes."""

from __future__ import annotations

import ctypes
import subprocess
from pathlib import Path

from hardware_actor.serial_protocol import FLAG_FAILSAFE, FRAME_LEN, TYPE_TELEMETRY

FIRMWARE_DIR = Path(__file__).resolve().parent
SCHEDULE_SLOTS = 10


def build(build_dir: Path, target: str = "host") -> Path:
    """Run ``make <target>`` into ``build_dir``; return the built artefact (``.so``, the ``rig_simavr``
    harness built from ``harness/harness.c`` or ``.hex``).

    Raises ``subprocess.CalledProcessError`` with the compiler output when the build fails.
    """
    build_dir.mkdir(parents=True, exist_ok=True)
    subprocess.run(
        ["make", "-s", "-C", str(FIRMWARE_DIR), f"BUILD={build_dir}", target],
        check=True,
        capture_output=True,
        text=True,
    )
    return build_dir / {"host": "librigcore.so", "simavr": "rig_simavr"}.get(target, "rig_firmware.hex")


def _bind(lib: ctypes.CDLL) -> ctypes.CDLL:
    p, u8, u16, u32 = ctypes.c_void_p, ctypes.c_uint8, ctypes.c_uint16, ctypes.c_uint32
    signatures = {
        "rig_init": ([p], None),
        "rig_feed_bytes": ([p, ctypes.c_char_p, u16, u32], u16),
        "rig_tick": ([p, u32], u8),
        "rig_crc16": ([ctypes.c_char_p, u8], u16),
        "rig_telemetry": ([p, ctypes.c_char_p], u8),
        "rig_ppm_schedule": ([p, ctypes.POINTER(u16)], None),
        "rig_channel": ([p, u8], u16),
        "rig_flags": ([p], u8),
        "rig_last_seq": ([p], u16),
        "rig_rejected": ([p], u16),
        "rig_refused": ([p], u16),
        "rig_core_size": ([], u16),
    }
    for name, (args, res) in signatures.items():
        fn = getattr(lib, name)
        fn.argtypes, fn.restype = args, res
    return lib


class FirmwareCore:
    """One instance of the firmware's parser + watchdog + PPM schedule, running the real C code.

    Not thread-safe: one owner feeds bytes and ticks it, as the firmware's main loop does.
    """

    def __init__(self, library: Path) -> None:
        self._lib = _bind(ctypes.CDLL(str(library)))
        self._state = ctypes.create_string_buffer(self._lib.rig_core_size())
        self._lib.rig_init(self._state)

    def feed(self, data: bytes, now_ms: int) -> int:
        """Feed received bytes at time ``now_ms``; return how many command frames they applied (a valid
        frame can be refused: see :attr:`refused`)."""
        t, done = now_ms & 0xFFFFFFFF, 0
        for start in range(0, len(data), 0xFFFF):
            chunk = data[start : start + 0xFFFF]
            done += self._lib.rig_feed_bytes(self._state, chunk, len(chunk), t)
        return done

    def crc16(self, data: bytes) -> int:
        """The firmware's CRC-16 of ``data`` (at most 255 bytes)."""
        return int(self._lib.rig_crc16(data, len(data)))

    def tick(self, now_ms: int) -> bool:
        """Run the watchdog at ``now_ms``; return True while in failsafe."""
        return bool(self._lib.rig_tick(self._state, now_ms & 0xFFFFFFFF))

    def telemetry(self) -> bytes:
        """The telemetry frame the firmware would send now."""
        out = ctypes.create_string_buffer(FRAME_LEN[TYPE_TELEMETRY])
        n = self._lib.rig_telemetry(self._state, out)
        return out.raw[:n]

    def schedule(self) -> list[int]:
        """The PPM train slot durations in us: (pulse, gap) per channel, then pulse and sync gap."""
        slots = (ctypes.c_uint16 * SCHEDULE_SLOTS)()
        self._lib.rig_ppm_schedule(self._state, slots)
        return list(slots)

    @property
    def channels(self) -> tuple[int, int, int, int]:
        """The PPM pulse widths the firmware applies now."""
        return tuple(self._lib.rig_channel(self._state, i) for i in range(4))

    @property
    def failsafe(self) -> bool:
        """True while the outputs are the failsafe values (boot, or watchdog expired), latched until a
        re-arm frame (a command at exactly the failsafe pose)."""
        return bool(self._lib.rig_flags(self._state) & FLAG_FAILSAFE)

    @property
    def last_seq(self) -> int:
        """Sequence number of the last accepted command frame."""
        return int(self._lib.rig_last_seq(self._state))

    @property
    def rejected(self) -> int:
        """Frames the parser dropped (bad type, bad CRC, PPM out of range)."""
        return int(self._lib.rig_rejected(self._state))

    @property
    def refused(self) -> int:
        """Valid frames not applied: latched failsafe (not the re-arm pose), or a seq not newer than the
        last applied one (wrap-aware)."""
        return int(self._lib.rig_refused(self._state))
