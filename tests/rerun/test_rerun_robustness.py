"""The logger never stops an actor: a viewer that dies, a viewer that was never there, a failing painter."""

from __future__ import annotations

import socket
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from rerun.chunk import RrdReader

from actors.rerun_log.config import RerunConfig
from actors.rerun_log.logger import RolloutLogger
from actors.rerun_log.painter import ScenePainter, StepView
from actors.rerun_log.viewer import rerun_executable
from tests.rerun.helpers import rollout


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def viewer(tmp_path: Path) -> Iterator[tuple[subprocess.Popen, int, Path]]:
    """A real headless rerun gRPC server recording to a file; waits until it accepts connections."""
    port, out = free_port(), tmp_path / "viewer.rrd"
    proc = subprocess.Popen([rerun_executable(), "--serve-grpc", "--port", str(port), "--save", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    deadline = time.monotonic() + 20.0
    while True:
        try:
            socket.create_connection(("127.0.0.1", port), 0.2).close()
            break
        except OSError:
            assert proc.poll() is None and time.monotonic() < deadline, "rerun server did not start"
            time.sleep(0.05)
    yield proc, port, out
    proc.kill()
    proc.wait()


def cfg(**kw: object) -> RerunConfig:
    return RerunConfig(recording_id="run-1", every_k_episodes=1, **kw)


def test_actor_keeps_acting_when_the_viewer_disappears(viewer: tuple[subprocess.Popen, int, Path]) -> None:
    proc, port, out = viewer
    c = cfg(mode="connect", address=f"127.0.0.1:{port}", flush_every_s=0.01)
    logger = RolloutLogger.for_env(c, "pendulum-sim-0", _env())
    assert logger.enabled
    steps = _drive(logger, 20)
    logger.flush(timeout_s=5.0)
    proc.kill()
    proc.wait()
    start = time.monotonic()
    steps += _drive(logger, 400)
    logger.close()
    assert steps == 420 and logger.steps == 420
    assert time.monotonic() - start < 10.0  # no 5 s connection waits per flush
    received = sum(c.num_rows for c in RrdReader(out).stream() if c.entity_path.endswith("series/reward"))
    assert received >= 20  # what was sent before the viewer died did arrive


def test_no_viewer_at_the_address_turns_logging_off_without_blocking() -> None:
    start = time.monotonic()
    logger = rollout(
        "Pendulum-v1", "pendulum-sim-0", cfg(mode="connect", address=f"127.0.0.1:{free_port()}"), 10
    )
    assert not logger.enabled and logger.steps == 10
    assert time.monotonic() - start < 3.0


class Broken(ScenePainter):
    def step(self, rec: object, path: str, k: int, view: StepView) -> None:
        raise ValueError("bad value")


def test_failing_painter_is_counted_then_switched_off(tmp_path: Path) -> None:
    c = cfg(rrd_dir=str(tmp_path), max_errors=5)
    logger = RolloutLogger.open(c, "broken", Broken(), 1)
    _drive(logger, 12)
    assert logger.errors == 5 and not logger.enabled and logger.steps == 12


def _env():
    from envs.factory import make_vector_env

    return make_vector_env("Pendulum-v1", 2)


def _drive(logger: RolloutLogger, steps: int) -> int:
    """Call the logger like the acting loop does, with fake batch values (2 envs, never done)."""
    obs, act = np.zeros((2, 3)), np.zeros((2, 1))
    for _ in range(steps):
        logger(obs, act, np.ones(2), np.zeros(2, bool), np.zeros(2, bool), {}, 0)
    return steps
