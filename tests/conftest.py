"""Shared fixtures: one real local Ray for the whole session (Ray's testing tips), one torch thread in the
test process, as in every actor (a second thread only spins against the Ray workers on 2 cores), and the
shipped policies' re-flights, flown in the background while the rest of the suite runs."""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import Future, ProcessPoolExecutor

import pytest

REFLIGHT = "test_policy_reflies_inside_its_committed_interval_on_the_tables_test_seeds"
_FLIGHTS = pytest.StashKey[tuple[ProcessPoolExecutor, dict[tuple[str, str], Future]]]()


@pytest.hookimpl(trylast=True)  # after -k and -m have deselected what will not run
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Start the selected re-flights of shipped policies now, one process per core (at most 4) at the
    lowest priority, and move their tests to the end. They are pure CPU and deterministic, so at nice 19
    they take mostly what the rest of the suite leaves idle (the core its one-process units do not use,
    the time its Ray and rig tests wait on real time), and a timed test beside them loses little; the tests
    collect the outcomes."""
    reflights = [i for i in items if getattr(i, "originalname", "") == REFLIGHT]
    if not reflights or config.option.collectonly:
        return
    items[:] = [i for i in items if getattr(i, "originalname", "") != REFLIGHT] + reflights
    from deploy.studies.results.fly import fly_folder

    table = reflights[0].module.TABLE  # type: ignore[attr-defined]  # the committed results table
    rows = [i.callspec.params["row"] for i in reflights]  # type: ignore[attr-defined]
    jobs = [(row, folder, table[row.name]["episodes"]) for row in rows for folder in row.policies]
    jobs.sort(key=lambda job: -table[job[0].name]["seconds"] / len(job[0].policies))  # the longest first
    spawn = multiprocessing.get_context("spawn")  # a fork would copy this process's torch threads
    workers = min(len(os.sched_getaffinity(0)), 4, len(jobs))  # each holds torch and an env batch: bounded
    pool = ProcessPoolExecutor(workers, mp_context=spawn, initializer=os.nice, initargs=(19,))
    flights = {
        (row.name, folder): pool.submit(fly_folder, row, folder, episodes) for row, folder, episodes in jobs
    }
    config.stash[_FLIGHTS] = (pool, flights)


def pytest_unconfigure(config: pytest.Config) -> None:
    """Stop the re-flights a cut-short session left running."""
    if _FLIGHTS in config.stash:
        config.stash[_FLIGHTS][0].shutdown(cancel_futures=True)


@pytest.fixture(scope="session")
def reflown(request: pytest.FixtureRequest) -> dict[tuple[str, str], Future]:
    """The background re-flights: ``(row, policy folder)`` -> the future of its outcomes."""
    return request.config.stash[_FLIGHTS][1]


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
