"""Open a process's stream into the run's one recording: an .rrd file, a viewer over gRPC, or nothing."""

from __future__ import annotations

import logging
import socket
from pathlib import Path
from urllib.parse import urlparse

import rerun as rr
import rerun.blueprint as rrb

from actors.rerun_log.config import RerunConfig

log = logging.getLogger(__name__)


def grpc_url(address: str) -> str:
    """``HOST:PORT`` -> ``rerun+http://HOST:PORT/proxy``; a ``rerun+http(s)://`` URL is returned as is."""
    if "://" in address:
        return address
    return f"rerun+http://{address}/proxy"


def reachable(url: str, timeout_s: float) -> bool:
    """Whether something accepts TCP connections at the URL's host and port within ``timeout_s``."""
    parts = urlparse(url)
    try:
        socket.create_connection((parts.hostname, parts.port or 9876), timeout_s).close()
    except OSError:
        return False
    return True


def open_stream(
    cfg: RerunConfig, process: str, blueprint: rrb.Blueprint | None = None
) -> rr.RecordingStream | None:
    """A stream for ``process`` into the run's recording, or ``None`` when logging is off or impossible.

    ``cfg`` must be resolved (see :func:`actors.rerun_log.viewer.resolve`): mode ``save`` with
    ``rrd_dir`` or ``connect`` with ``address``. A viewer that does not answer within
    ``connect_timeout_s`` turns logging off with a warning instead of blocking (rerun would wait ~5 s).
    """
    if cfg.mode == "off":
        return None
    if cfg.recording_id is None:
        raise ValueError("rerun.recording_id: unset; the driver must resolve the config first")
    rec = rr.RecordingStream(cfg.application_id, recording_id=cfg.recording_id)
    if cfg.mode == "save":
        if cfg.rrd_dir is None:
            raise ValueError("rerun.rrd_dir: unset for mode 'save'")
        Path(cfg.rrd_dir).mkdir(parents=True, exist_ok=True)
        rec.save(Path(cfg.rrd_dir) / f"{process}.rrd", default_blueprint=blueprint)
        return rec
    if cfg.mode != "connect" or cfg.address is None:
        raise ValueError(f"rerun.mode {cfg.mode!r}: unresolved (need save, or connect with an address)")
    url = grpc_url(cfg.address)
    if not reachable(url, cfg.connect_timeout_s):
        log.warning("rerun: no viewer at %s; %s does not log", url, process)
        return None
    rec.connect_grpc(url, default_blueprint=blueprint)
    return rec
