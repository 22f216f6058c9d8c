"""The framed binary serial protocol between the rig laptop and the Arduino (see README, "Serial frames").

Every frame is ``A5 5A | type u8 | seq u16le | payload | crc16 u16le``; the CRC is CRC-16/CCITT-FALSE over
type, seq and payload. A command (``0x01``) carries 4 x uint16 PPM in microseconds; telemetry (``0x81``)
echoes the last applied seq, the applied PPM, a flags byte, the firmware's count of malformed frames
(``rejected``) and of valid frames it did not apply (``refused``: latched failsafe or an old seq).
The constants mirror ``firmware/src/rig_core.h``; the tests check both ends agree byte for byte.
"""

from __future__ import annotations

import binascii
import struct
from dataclasses import dataclass, field

SYNC = b"\xa5\x5a"
TYPE_COMMAND = 0x01
TYPE_TELEMETRY = 0x81
HEADER = struct.Struct("<2sBH")
COMMAND_PAYLOAD = struct.Struct("<4H")
TELEMETRY_PAYLOAD = struct.Struct("<4HBHH")
CRC = struct.Struct("<H")
PAYLOAD_BY_TYPE = {TYPE_COMMAND: COMMAND_PAYLOAD, TYPE_TELEMETRY: TELEMETRY_PAYLOAD}
FRAME_LEN = {t: HEADER.size + p.size + CRC.size for t, p in PAYLOAD_BY_TYPE.items()}
FLAG_FAILSAFE = 0x01
FLAG_EVER_VALID = 0x02
FLAG_WDT_RESET = 0x04
PPM_MIN, PPM_MAX = 1100, 1900


def crc16(data: bytes) -> int:
    """CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF), as computed by the firmware."""
    return binascii.crc_hqx(data, 0xFFFF)


@dataclass(frozen=True)
class CommandFrame:
    """One PPM command to the Arduino: sequence number and 4 channel pulse widths in microseconds."""

    seq: int
    ppm: tuple[int, int, int, int]


@dataclass(frozen=True)
class Telemetry:
    """The Arduino's report: last applied seq, applied PPM, flags, malformed and refused frame counts."""

    last_seq: int
    ppm: tuple[int, int, int, int]
    flags: int
    rejected: int
    refused: int = 0

    @property
    def failsafe(self) -> bool:
        """True while the firmware holds the failsafe outputs (boot, or its watchdog expired), latched
        until a re-arm frame (a command at exactly the failsafe pose)."""
        return bool(self.flags & FLAG_FAILSAFE)


Frame = CommandFrame | Telemetry


def _frame(frame_type: int, seq: int, payload: bytes) -> bytes:
    body = HEADER.pack(SYNC, frame_type, seq & 0xFFFF)[2:] + payload
    return SYNC + body + CRC.pack(crc16(body))


def encode_command(seq: int, ppm: tuple[int, int, int, int] | list[int]) -> bytes:
    """Encode a command frame; raises ``ValueError`` if a channel is outside 1100..1900 us."""
    values = tuple(int(v) for v in ppm)
    if len(values) != 4 or any(not PPM_MIN <= v <= PPM_MAX for v in values):
        raise ValueError(f"PPM must be 4 values in {PPM_MIN}..{PPM_MAX}, got {values}")
    return _frame(TYPE_COMMAND, seq, COMMAND_PAYLOAD.pack(*values))


def encode_telemetry(t: Telemetry) -> bytes:
    """Encode a telemetry frame (what the firmware sends; used by tests and tools)."""
    payload = TELEMETRY_PAYLOAD.pack(*t.ppm, t.flags, t.rejected, t.refused)
    return _frame(TYPE_TELEMETRY, t.last_seq, payload)


def _parse(frame_type: int, seq: int, payload: bytes) -> Frame | None:
    if frame_type == TYPE_COMMAND:
        ppm = COMMAND_PAYLOAD.unpack(payload)
        if any(not PPM_MIN <= v <= PPM_MAX for v in ppm):
            return None
        return CommandFrame(seq, ppm)
    *channels, flags, rejected, refused = TELEMETRY_PAYLOAD.unpack(payload)
    return Telemetry(seq, tuple(channels), flags, rejected, refused)


@dataclass
class FrameDecoder:
    """Streaming decoder: feed arbitrary byte chunks, get whole valid frames back.

    Garbage before a sync marker is skipped (``skipped_bytes``); frames with an unknown type, a bad CRC or
    out-of-range PPM are dropped and counted in ``rejected``, and decoding resumes one byte after the bad
    frame's sync so a frame hidden inside garbage is still found. The buffer never exceeds one frame.
    """

    accept: frozenset[int] = frozenset(PAYLOAD_BY_TYPE)
    rejected: int = 0
    skipped_bytes: int = 0
    _buf: bytearray = field(default_factory=bytearray, repr=False)

    def feed(self, data: bytes) -> list[Frame]:
        """Consume ``data`` and return the frames it completed, in order."""
        self._buf += data
        out: list[Frame] = []
        while True:
            start = self._buf.find(SYNC)
            if start < 0:
                keep = 1 if self._buf.endswith(SYNC[:1]) else 0
                self.skipped_bytes += len(self._buf) - keep
                del self._buf[: len(self._buf) - keep]
                return out
            self.skipped_bytes += start
            del self._buf[:start]
            if len(self._buf) < HEADER.size:
                return out
            frame_type = self._buf[2]
            if frame_type not in self.accept:
                self._reject()
                continue
            size = FRAME_LEN[frame_type]
            if len(self._buf) < size:
                return out
            frame = self._check(bytes(self._buf[:size]), frame_type)
            if frame is None:
                self._reject()
                continue
            del self._buf[:size]
            out.append(frame)

    def _check(self, raw: bytes, frame_type: int) -> Frame | None:
        body, (crc,) = raw[2:-2], CRC.unpack(raw[-2:])
        if crc16(body) != crc:
            return None
        _, _, seq = HEADER.unpack(raw[: HEADER.size])
        return _parse(frame_type, seq, raw[HEADER.size : -2])

    def _reject(self) -> None:
        self.rejected += 1
        del self._buf[:1]
