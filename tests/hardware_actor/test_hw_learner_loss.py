"""The hardware actor keeps flying when the learner and the replay vanish mid-run, and loses nothing."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import numpy as np
import pytest

from actors.chunker import TransitionChunker
from actors.noise import ActionNoise, NoiseConfig
from actors.policy import LocalPolicy
from hardware_actor.actor import HardwareActor
from hardware_actor.rig_env import RigEnv
from hardware_actor.spool import SpoolRecord, SpoolSender, TransitionSpool
from learner.batch import PolicyWeights

pytestmark = pytest.mark.firmware
STEPS = 6


class Remote:
    """The learner's weight store and the replay; after ``kill`` one hangs and the other refuses."""

    def __init__(self, weights: PolicyWeights) -> None:
        self.weights, self.stored, self.killed = weights, {}, threading.Event()
        self.never = threading.Event()

    def get_if_newer(self, version: int) -> PolicyWeights | None:
        if self.killed.is_set():
            self.never.wait()  # a dead node: the call never returns
        return self.weights if version < self.weights.version else None

    def send(self, rec: SpoolRecord) -> None:
        if self.killed.is_set():
            time.sleep(0.05)
            raise TimeoutError("replay did not answer")
        self.stored[rec.key] = len(rec.batch)


def test_actor_keeps_its_rate_and_spools_everything_when_learner_and_replay_die(
    emulated, tmp_path: Path
) -> None:
    _, link, mocap = emulated
    env = RigEnv("tether/MAV-StringClimb-v0", link, mocap, confirm=lambda: True, max_episode_steps=STEPS)
    policy = LocalPolicy(23, 4, (16,))
    remote = Remote(PolicyWeights(1, {k: v.numpy().copy() for k, v in policy.net.state_dict().items()}))
    spool = TransitionSpool(tmp_path, "rig0")
    sender = SpoolSender(spool, remote.send, retry_s=0.01)
    actor = HardwareActor(
        env, policy, ActionNoise(NoiseConfig(kind="gaussian", sigma=0.1), 1, 4, np.random.default_rng(0)),
        TransitionChunker(1, 23, 4, gamma=0.99, n_step=1, chunk_size=2, source="real", actor_id="rig0"),
        spool, sender, remote.get_if_newer, weights_timeout_s=0.2,
    )  # fmt: skip
    assert actor.refresh_weights() and policy.version == 1  # healthy: the learner's weights are in
    real_step = env.step

    def step_then_kill(action: np.ndarray) -> tuple:
        out = real_step(action)
        if env._steps == 2:  # two steps into the first episode, both remotes go away
            remote.killed.set()
        return out

    env.step = step_then_kill  # type: ignore[method-assign]
    start = time.monotonic()
    first, second = actor.run_episode(), actor.run_episode()  # the second flies with no remote at all
    elapsed = time.monotonic() - start
    assert remote.killed.is_set() and first.steps >= 2
    for report in (first, second):
        assert report.steps == STEPS or report.safety is not None  # completed, or a safety trip to idle
        assert report.max_overrun_s < 0.05  # the control loop kept its 5 Hz rate
    assert elapsed < 2 * (STEPS + 10) * env.period + 2 * 0.2 + 1.0  # ramps, steps, bounded weight waits
    assert policy.version == 1 and sender.failures >= 1  # still flying the weights it had
    total = first.steps + second.steps
    records = list(spool.records())
    assert sum(len(r.batch) for r in records) == total  # every transition is on disk
    assert len(spool.pending()) >= 1 and sum(remote.stored.values()) < total
    remote.killed.clear()  # the replay comes back: the spool resends what it missed, exactly those
    assert sender.drain(timeout=5.0) and sum(remote.stored.values()) == total
    remote.never.set()
    actor.close()
