"""The laptop end of the serial link: send PPM command frames with pyserial, decode telemetry in a thread."""

from __future__ import annotations

import threading

import serial

from hardware_actor.serial_protocol import TYPE_TELEMETRY, FrameDecoder, Telemetry, encode_command


class SerialLink:
    """Owns the port (``url`` is a device path, a pty, or any pyserial URL such as ``loop://``)."""

    def __init__(self, url: str, baudrate: int = 115200) -> None:
        self.port = serial.serial_for_url(url, baudrate=baudrate, timeout=0.02)
        self.decoder = FrameDecoder(accept=frozenset({TYPE_TELEMETRY}))
        self._seq = 0
        self._latest: Telemetry | None = None
        self._cond = threading.Condition()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._read, name="serial-telemetry", daemon=True)
        self._thread.start()

    def send(self, ppm: tuple[int, int, int, int]) -> int:
        """Write one command frame (never blocks on the Arduino); return its sequence number."""
        self._seq = (self._seq + 1) & 0xFFFF
        self.port.write(encode_command(self._seq, ppm))
        return self._seq

    def latest(self) -> Telemetry | None:
        """The newest telemetry frame, or None before the first."""
        with self._cond:
            return self._latest

    def wait_ack(self, seq: int, timeout: float) -> Telemetry | None:
        """Telemetry acknowledging ``seq`` (or later), or None after ``timeout`` seconds."""
        with self._cond:
            ok = self._cond.wait_for(
                lambda: self._latest is not None and self._latest.last_seq == seq, timeout
            )
            return self._latest if ok else None

    def close(self) -> None:
        """Stop the reader and close the port."""
        self._stop.set()
        self._thread.join(timeout=1.0)
        self.port.close()

    def _read(self) -> None:
        while not self._stop.is_set():
            try:
                data = self.port.read(64)
            except (serial.SerialException, OSError, TypeError):
                return  # port closed under us
            for frame in self.decoder.feed(data):
                with self._cond:
                    self._latest = frame  # type: ignore[assignment]  (only telemetry is accepted)
                    self._cond.notify_all()
