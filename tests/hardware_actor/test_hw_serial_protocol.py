"""The serial frame codec on its own: CRC, exact frame bytes, and the streaming decoder's resync and counts.

Expected bytes are written out by hand or built by :func:`raw`, a second framing with a bitwise CRC.
"""

from __future__ import annotations

import pytest

from hardware_actor.serial_protocol import (
    TYPE_COMMAND,
    TYPE_TELEMETRY,
    CommandFrame,
    FrameDecoder,
    Telemetry,
    crc16,
    encode_command,
    encode_telemetry,
)

PPM = (1100, 1500, 1900, 1700)
COMMAND = CommandFrame(0x1234, PPM)
TELEMETRY = Telemetry(0xBEEF, (1100, 1100, 1500, 1500), 0x03, 0x0102, 0x0304)


def bitwise_crc(data: bytes) -> int:
    """CRC-16/CCITT-FALSE one bit at a time: poly 0x1021, init 0xFFFF, no reflection, no final xor."""
    crc = 0xFFFF
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021 if crc & 0x8000 else crc << 1) & 0xFFFF
    return crc


def raw(frame_type: int, seq: int, payload: bytes) -> bytes:
    """A frame framed by hand: sync, type, little-endian seq, payload, little-endian CRC of the middle."""
    body = bytes([frame_type]) + seq.to_bytes(2, "little") + payload
    return b"\xa5\x5a" + body + bitwise_crc(body).to_bytes(2, "little")


def ppm_payload(*channels: int) -> bytes:
    return b"".join(c.to_bytes(2, "little") for c in channels)


@pytest.mark.parametrize("data", [b"", b"\x00", b"123456789", bytes(range(256))])
def test_the_crc_is_ccitt_false(data: bytes) -> None:
    assert crc16(data) == bitwise_crc(data)
    assert crc16(b"123456789") == 0x29B1  # the catalogue's check value


def test_a_command_frame_byte_for_byte() -> None:
    body = bytes.fromhex("01 3412 4c04 dc05 6c07 a406")
    assert encode_command(0x1234, PPM) == b"\xa5\x5a" + body + bitwise_crc(body).to_bytes(2, "little")
    assert len(encode_command(0x1234, PPM)) == 15


def test_a_telemetry_frame_byte_for_byte() -> None:
    body = bytes.fromhex("81 efbe 4c04 4c04 dc05 dc05 03 0201 0403")
    assert encode_telemetry(TELEMETRY) == b"\xa5\x5a" + body + bitwise_crc(body).to_bytes(2, "little")
    assert len(encode_telemetry(TELEMETRY)) == 20


def test_the_seq_wraps_at_16_bits() -> None:
    assert encode_command(0x1_0005, PPM) == raw(TYPE_COMMAND, 5, ppm_payload(*PPM))
    assert FrameDecoder().feed(encode_command(0xFFFF + 6, PPM)) == [CommandFrame(5, PPM)]


@pytest.mark.parametrize(
    "ppm", [(1099, 1500, 1500, 1500), (1500, 1500, 1500, 1901), (1500, 1500, 1500), (1500,) * 5]
)
def test_a_command_out_of_range_or_of_the_wrong_width_is_refused(ppm: tuple[int, ...]) -> None:
    with pytest.raises(ValueError, match=r"in 1100\.\.1900"):
        encode_command(1, ppm)  # type: ignore[arg-type]


def test_a_float_channel_is_sent_as_its_whole_microseconds() -> None:
    assert encode_command(1, [1100.9, 1500.0, 1899.5, 1500]) == raw(
        TYPE_COMMAND, 1, ppm_payload(1100, 1500, 1899, 1500)
    )


@pytest.mark.parametrize(("flags", "failsafe"), [(0x00, False), (0x01, True), (0x02, False), (0x07, True)])
def test_failsafe_is_the_low_flag_bit(flags: int, failsafe: bool) -> None:
    assert Telemetry(0, PPM, flags, 0).failsafe is failsafe


def test_each_frame_decodes_to_what_was_encoded() -> None:
    decoder = FrameDecoder()
    assert decoder.feed(raw(TYPE_COMMAND, 0x1234, ppm_payload(*PPM))) == [COMMAND]
    assert decoder.feed(encode_telemetry(TELEMETRY)) == [TELEMETRY]
    assert (decoder.rejected, decoder.skipped_bytes) == (0, 0)


def test_a_frame_fed_a_byte_at_a_time_comes_out_with_its_last_byte() -> None:
    decoder, frame = FrameDecoder(), encode_command(7, PPM)
    outs = [decoder.feed(frame[i : i + 1]) for i in range(len(frame))]
    assert outs == [[]] * (len(frame) - 1) + [[CommandFrame(7, PPM)]]


def test_a_partial_frame_after_a_whole_one_waits_for_the_rest() -> None:
    decoder, frame = FrameDecoder(), encode_command(7, PPM)
    assert decoder.feed(frame + frame[:5]) == [CommandFrame(7, PPM)]
    assert decoder.feed(frame[5:]) == [CommandFrame(7, PPM)]
    assert (decoder.rejected, decoder.skipped_bytes) == (0, 0)


def test_garbage_is_skipped_and_counted() -> None:
    decoder = FrameDecoder()
    assert decoder.feed(b"\x00\x11\x22" + encode_command(7, PPM) + b"\x33\x44") == [CommandFrame(7, PPM)]
    assert decoder.skipped_bytes == 5
    assert decoder.feed(b"\x55" * 1000) == [] and decoder.skipped_bytes == 1005
    assert decoder.rejected == 0


def test_a_trailing_first_sync_byte_is_kept_for_the_next_chunk() -> None:
    decoder, frame = FrameDecoder(), encode_command(7, PPM)
    assert decoder.feed(b"\x01" + frame[:1]) == [] and decoder.skipped_bytes == 1
    assert decoder.feed(frame[1:]) == [CommandFrame(7, PPM)] and decoder.skipped_bytes == 1


def test_the_type_is_judged_once_the_header_is_in() -> None:
    decoder = FrameDecoder()
    assert decoder.feed(b"\xa5\x5a\x07\x00") == [] and decoder.rejected == 0
    assert decoder.feed(b"\x00") == [] and decoder.rejected == 1
    assert decoder.skipped_bytes == 4  # what follows the bad frame's first byte, sync-free


def test_a_frame_hidden_inside_a_bad_one_is_found() -> None:
    good = encode_command(9, PPM)
    claimed = b"\xa5\x5a\x81" + good + b"\x00\x00"  # 20 bytes: a telemetry frame with a wrong CRC
    decoder = FrameDecoder()
    assert decoder.feed(claimed) == [CommandFrame(9, PPM)]
    assert (decoder.rejected, decoder.skipped_bytes) == (1, 4)  # 5a 81 before the frame, 00 00 after
    truncated = FrameDecoder()
    assert truncated.feed(good[:7] + good) == [CommandFrame(9, PPM)]
    assert (truncated.rejected, truncated.skipped_bytes) == (1, 6)


def test_a_bad_crc_is_rejected_and_the_next_frame_still_decodes() -> None:
    good = encode_command(3, PPM)
    decoder = FrameDecoder()
    assert decoder.feed(good[:-1] + bytes([good[-1] ^ 0x01])) == [] and decoder.rejected == 1
    assert decoder.feed(good[:-2] + bytes([good[-2] ^ 0x80]) + good[-1:]) == [] and decoder.rejected == 2
    assert decoder.feed(good) == [CommandFrame(3, PPM)] and decoder.rejected == 2


@pytest.mark.parametrize("ppm", [(1099, 1500, 1500, 1500), (1500, 1500, 1500, 1901), (1500, 2000, 0, 1500)])
def test_a_received_command_out_of_range_is_rejected(ppm: tuple[int, ...]) -> None:
    decoder = FrameDecoder()
    assert decoder.feed(raw(TYPE_COMMAND, 4, ppm_payload(*ppm))) == [] and decoder.rejected == 1


def test_a_decoder_drops_the_types_it_does_not_accept() -> None:
    decoder = FrameDecoder(accept=frozenset({TYPE_TELEMETRY}))
    assert decoder.feed(encode_command(1, PPM) + encode_telemetry(TELEMETRY)) == [TELEMETRY]
    assert decoder.rejected == 1
