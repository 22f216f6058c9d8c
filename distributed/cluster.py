"""Start or join Ray: a local embedded instance by default, an existing cluster with an address."""

from __future__ import annotations

import contextlib
import logging
import os
from collections.abc import Iterator
from pathlib import Path

import ray

from distributed.config import ClusterConfig

PROJECT_ROOT = Path(__file__).resolve().parent.parent
LOOPBACK = "127.0.0.1"
AUTH_MODE_ENV = "RAY_AUTH_MODE"

log = logging.getLogger(__name__)


class ClusterAuthError(ValueError):
    """Joining a cluster would switch Ray's token authentication off (one line for the CLI)."""


def start_ray(cfg: ClusterConfig, resources: dict[str, float] | None = None) -> None:
    """``ray.init`` for a run; token authentication stays on (see the README on how nodes get the token).

    Without an address a private local Ray starts (``address="local"``), sized by ``num_cpus`` and offering
    the custom ``resources`` (``rig: 1`` for an emulated rig); a cluster's nodes declare their own. Its
    processes (GCS, raylet, object manager, agents, workers, this driver) listen on 127.0.0.1 only. With
    ``auto`` or ``HOST:PORT`` the driver joins that cluster with token auth and ships this project as the
    working dir; ``RAY_AUTH_MODE=disabled`` is refused there unless ``cluster.allow_no_auth``
    (:class:`ClusterAuthError`).
    """
    if ray.is_initialized():
        return
    if cfg.address is None:
        with _loopback_node():
            ray.init(
                address="local",
                num_cpus=cfg.num_cpus,
                resources=resources,
                include_dashboard=False,
                object_store_memory=cfg.object_store_mb * 1024**2,
                namespace=cfg.namespace,
                log_to_driver=True,
                _node_ip_address=LOOPBACK,
            )
        node_ip = ray.util.get_node_ip_address()
        if node_ip != LOOPBACK:
            log.warning(
                "the local Ray took node IP %s instead of %s: it listens beyond loopback", node_ip, LOOPBACK
            )
        return
    _require_token_auth(cfg)
    ray.init(
        address=cfg.address,
        namespace=cfg.namespace,
        runtime_env={
            "working_dir": str(PROJECT_ROOT),
            "excludes": [".venv/", ".git/", "runs/", "*.rrd", "build/", "__pycache__/"],
        },
    )


@contextlib.contextmanager
def _loopback_node() -> Iterator[None]:
    """Let ``ray.init`` keep ``_node_ip_address=127.0.0.1`` (every Ray server then binds loopback).

    On Linux Ray swaps a loopback node IP for the address other machines would reach it by
    (``services.resolve_ip_for_localhost``), unless multi-node clusters are off, as on macOS/Windows
    (``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0``, read once at import into ``ray_constants.ENABLE_RAY_CLUSTER``).
    A private local Ray never takes other nodes, so the flag is off while it starts. The GCS, raylet,
    object manager, core workers and agents are handed ``--node-ip-address=127.0.0.1`` and bind it.
    """
    from ray._private import ray_constants

    before = getattr(ray_constants, "ENABLE_RAY_CLUSTER", None)
    ray_constants.ENABLE_RAY_CLUSTER = False
    try:
        yield
    finally:
        if before is None:
            del ray_constants.ENABLE_RAY_CLUSTER
        else:
            ray_constants.ENABLE_RAY_CLUSTER = before


def _require_token_auth(cfg: ClusterConfig) -> None:
    """Token mode for a driver joining by address; ``RAY_AUTH_MODE=disabled`` only with the opt-out.

    Ray reads ``RAY_AUTH_MODE`` into its config when it is imported, and with an explicit ``HOST:PORT``
    it never switches token mode on by itself, so setting the variable here is followed by a reload.
    """
    mode = os.environ.get(AUTH_MODE_ENV)
    if mode is not None and mode.strip().lower() == "disabled":
        if not cfg.allow_no_auth:
            raise ClusterAuthError(
                f"cluster.address={cfg.address}: {AUTH_MODE_ENV}=disabled would join without token "
                f"authentication; unset it or export {AUTH_MODE_ENV}=token (token in ~/.ray/auth_token or "
                "RAY_AUTH_TOKEN), or set cluster.allow_no_auth=true on a trusted test network only"
            )
        log.warning("joining %s with token authentication off (cluster.allow_no_auth)", cfg.address)
        return
    if mode is None:
        from ray._raylet import Config  # type: ignore[attr-defined]  # compiled; its .pyi omits Config

        os.environ[AUTH_MODE_ENV] = "token"
        Config.initialize("")  # as Ray's own token set-up does: this process now sees token mode too
