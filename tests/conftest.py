"""Shared fixtures: one real local Ray for the whole session (Ray's testing tips), and one torch thread in
the test process, as in every actor (a second thread only spins against the Ray workers on 2 cores)."""

from __future__ import annotations

import os

import pytest


@pytest.fixture(scope="session", autouse=True)
def one_torch_thread() -> None:
    """The test process's torch on one thread (tests that want more set it themselves)."""
    import torch

    torch.set_num_threads(1)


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
