"""The rig's e-stop: a stop file (``tether rig stop`` writes it) or Ctrl-C, polled by ``RigEnv`` each step.

``RigEnv`` checks the e-stop before it sends a command and again at the end of every period, so a stop
reaches the PPM output within one control period.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import FrameType

STOP_FILE_ENV = "TETHER_STOP_FILE"


def default_stop_file(run_dir: Path | None = None) -> Path:
    """``$TETHER_STOP_FILE``, else ``RUN_DIR/STOP`` when a run folder is given, else ``~/.tether/STOP``."""
    if env := os.environ.get(STOP_FILE_ENV):
        return Path(env)
    return run_dir / "STOP" if run_dir is not None else Path.home() / ".tether" / "STOP"


def request_stop(path: Path, reason: str = "tether rig stop") -> None:
    """Raise the e-stop: create the stop file atomically (every poller sees it whole or not at all)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}")
    tmp.write_text(f"{time.strftime('%Y-%m-%dT%H:%M:%S')} {reason}\n")
    os.replace(tmp, path)


def clear_stop(path: Path) -> bool:
    """Remove the stop file (the operator re-arms the rig); True if there was one."""
    try:
        path.unlink()
    except FileNotFoundError:
        return False
    return True


class EStop:
    """Callable e-stop for ``RigEnv(estop=...)``: True once the stop file exists or :meth:`trigger` ran."""

    def __init__(self, stop_file: Path) -> None:
        self.stop_file = stop_file
        self._raised = threading.Event()

    def __call__(self) -> bool:
        return self._raised.is_set() or self.stop_file.exists()

    def trigger(self) -> None:
        """Raise the e-stop from this process (a signal handler, a GUI button)."""
        self._raised.set()

    @contextmanager
    def on_sigint(self) -> Iterator[EStop]:
        """While inside, the first Ctrl-C raises the e-stop; a second one interrupts as usual."""

        def handler(signum: int, frame: FrameType | None) -> None:
            if self._raised.is_set():
                raise KeyboardInterrupt
            self.trigger()

        previous = signal.signal(signal.SIGINT, handler)
        try:
            yield self
        finally:
            signal.signal(signal.SIGINT, previous)
