"""The health of a run's remote parts (replay, weight store): failed calls counted, an outage logged once,
and the run stopped once a part has been gone for longer than ``run.remote_grace_s``."""

from __future__ import annotations

import logging
import time

import ray

log = logging.getLogger("distributed.run")  # a run's log lines keep one name, whichever module logs
REMOTE_ERRORS = (ray.exceptions.RayError, ray.exceptions.GetTimeoutError)


class RemoteGone(RuntimeError):
    """A remote part of the run failed every call for longer than ``run.remote_grace_s``."""


class RemoteHealth:
    """Per remote part (``replay``, ``weight store``): failed calls are counted and logged once per outage;
    a part that fails every call for longer than ``grace_s`` raises :class:`RemoteGone`."""

    def __init__(self, grace_s: float) -> None:
        self.grace_s = grace_s
        self.failures: dict[str, int] = {}
        self._down_since: dict[str, float] = {}

    def failed(self, part: str, exc: BaseException) -> None:
        """Count a failed call to ``part``; raise :class:`RemoteGone` once its outage outlasts the grace."""
        now = time.monotonic()
        self.failures[part] = self.failures.get(part, 0) + 1
        since = self._down_since.setdefault(part, now)
        if since == now:
            log.warning("%s did not answer (%s); retrying or skipping", part, type(exc).__name__)
        if now - since > self.grace_s:
            raise RemoteGone(
                f"the {part} has not answered for {now - since:.0f} s (run.remote_grace_s = "
                f"{self.grace_s:g}): stopping; the checkpoint keeps the run for --resume"
            )

    def ok(self, part: str) -> None:
        """A call to ``part`` succeeded: its outage, if any, is over."""
        if self._down_since.pop(part, None) is not None:
            log.warning("%s answers again (%d failed calls so far)", part, self.failures[part])
