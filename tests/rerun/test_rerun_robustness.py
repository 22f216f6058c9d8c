"""The logger never stops an actor: a viewer that dies, a viewer that was never there, a failing painter."""

from __future__ import annotations

import contextlib
import os
import signal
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
    # its own process group: the venv's ``rerun`` is a Python wrapper whose child is the server, and
    # killing the wrapper alone would leave the server running
    proc = subprocess.Popen([rerun_executable(), "--serve-grpc", "--port", str(port), "--save", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)  # fmt: skip
    deadline = time.monotonic() + 20.0
    while True:
        try:
            socket.create_connection(("127.0.0.1", port), 0.2).close()
            break
        except OSError:
            assert proc.poll() is None and time.monotonic() < deadline, "rerun server did not start"
            time.sleep(0.05)
    yield proc, port, out
    _kill(proc)


def _saved_within(out: Path, rows: int, timeout_s: float) -> bool:
    """Whether the viewer's recording file holds ``rows`` reward rows before ``timeout_s`` (it is written
    as it arrives; a read of a partly written file may fail and is retried)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            chunks = list(RrdReader(out).stream())
        except Exception:  # a torn tail while the server writes
            chunks = []
        if sum(c.num_rows for c in chunks if c.entity_path.endswith("series/reward")) >= rows:
            return True
        time.sleep(0.05)
    return False


def _refused_within(port: int, timeout_s: float) -> bool:
    """Whether connecting to ``port`` is refused before ``timeout_s`` (a SIGKILLed server takes a moment)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            socket.create_connection(("127.0.0.1", port), 0.2).close()
        except OSError:
            return True
        time.sleep(0.05)
    return False


def _kill(proc: subprocess.Popen) -> None:
    """Kill the viewer's whole process group (the wrapper and the server it started) and reap it."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)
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
    assert _saved_within(out, 20, 10.0)  # the viewer got the first 20 steps
    _kill(proc)  # then it dies
    assert _refused_within(port, 5.0)  # the server is gone, not only its wrapper
    start = time.monotonic()
    steps += _drive(logger, 400)
    logger.close()
    assert steps == 420 and logger.steps == 420
    assert time.monotonic() - start < 10.0  # no 5 s connection waits per flush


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
