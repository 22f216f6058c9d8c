"""Start or join Ray: a local embedded instance by default, an existing cluster with an address."""

from __future__ import annotations

import os
from pathlib import Path

import ray

from distributed.config import ClusterConfig

PROJECT_ROOT = Path(__file__).resolve().parent.parent


def start_ray(cfg: ClusterConfig, resources: dict[str, float] | None = None) -> None:
    """``ray.init`` for a run; token authentication stays on (see the README on how nodes get the token).

    Without an address a private local Ray starts (``address="local"``), sized by ``num_cpus`` and offering
    the custom ``resources`` (``rig: 1`` for an emulated rig); a cluster's nodes declare their own. With
    ``auto`` or ``HOST:PORT`` the driver joins that cluster and ships this project as the working dir.
    """
    if ray.is_initialized():
        return
    if cfg.address is None:
        ray.init(
            address="local",
            num_cpus=cfg.num_cpus,
            resources=resources,
            include_dashboard=False,
            object_store_memory=cfg.object_store_mb * 1024**2,
            namespace=cfg.namespace,
            log_to_driver=True,
        )
        return
    os.environ.setdefault("RAY_AUTH_MODE", "token")
    ray.init(
        address=cfg.address,
        namespace=cfg.namespace,
        runtime_env={
            "working_dir": str(PROJECT_ROOT),
            "excludes": [".venv/", ".git/", "runs/", "*.rrd", "build/", "__pycache__/"],
        },
    )
