"""Shared fixtures: one real local Ray for the whole session (Ray's testing tips)."""

from __future__ import annotations

import os

import pytest


@pytest.fixture(scope="session")
def ray_local():
    """A private local Ray instance (``address="local"``), shut down at the end of the session."""
    import ray

    os.environ.setdefault("RAY_DEDUP_LOGS", "0")
    if not ray.is_initialized():
        ray.init(
            address="local",
            num_cpus=2,
            include_dashboard=False,
            object_store_memory=256 * 1024**2,
            log_to_driver=False,
            namespace="tether-tests",
        )
    yield ray
    ray.shutdown()
