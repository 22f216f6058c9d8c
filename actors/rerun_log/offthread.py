"""``OffThreadLogger``: a logger's sink work moved off a control loop that must never wait for it.

The rig's 5 Hz loop hands each step to a bounded queue (microseconds) and a daemon thread logs it. A sink
that stalls (a viewer that accepts the connection but never reads) then fills the queue, and further
steps are dropped and counted instead of blocking the loop; ``close`` waits a bounded time.
"""

from __future__ import annotations

import logging
import queue
import threading
from typing import Any

from actors.rerun_log.logger import RolloutLogger

log = logging.getLogger(__name__)


class OffThreadLogger:
    """Calls ``logger.log_single`` in a daemon thread; ``maxsize`` steps may wait, later ones are dropped."""

    def __init__(self, logger: RolloutLogger, maxsize: int = 256) -> None:
        self.logger, self.dropped = logger, 0
        self._queue: queue.Queue[tuple[Any, ...] | None] = queue.Queue(maxsize)
        self._thread = threading.Thread(target=self._run, name=f"rerun-{logger.actor_id}", daemon=True)
        self._thread.start()

    def log_single(self, *step: Any) -> None:
        """Queue one step (the arguments of :meth:`RolloutLogger.log_single`); never blocks."""
        try:
            self._queue.put_nowait(step)
        except queue.Full:
            self.dropped += 1

    def _run(self) -> None:
        while (step := self._queue.get()) is not None:
            self.logger.log_single(*step)
        self.logger.close()

    def close(self, timeout_s: float = 2.0) -> bool:
        """Log what is queued, then close the logger, waiting at most about ``timeout_s``; returns whether
        it finished (a stalled sink is left to its daemon thread)."""
        try:
            self._queue.put(None, timeout=timeout_s)
        except queue.Full:
            pass
        self._thread.join(timeout_s)
        if self._thread.is_alive():
            log.warning(
                "rerun logging of %s did not finish in %.1f s; left behind", self.logger.actor_id, timeout_s
            )
        if self.dropped:
            log.warning(
                "rerun logging of %s dropped %d steps (sink too slow)", self.logger.actor_id, self.dropped
            )
        return not self._thread.is_alive()
