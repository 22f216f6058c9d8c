"""A learner and replay that vanish mid-run: the episode in flight ends, the rig holds idle, none is lost."""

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
IDLE = (1100, 1100, 1500, 1500)


class Remote:
    """The learner's weight store and the replay; after ``kill`` one hangs and the other refuses.
    ``threads``: every thread that called either."""

    def __init__(self, weights: PolicyWeights) -> None:
        self.weights, self.stored, self.killed = weights, {}, threading.Event()
        self.never = threading.Event()
        self.threads: set[int] = set()

    def get_if_newer(self, version: int) -> PolicyWeights | None:
        self.threads.add(threading.get_ident())
        if self.killed.is_set():
            self.never.wait()  # a dead node: the call never returns
        return self.weights if version < self.weights.version else None

    def send(self, rec: SpoolRecord) -> None:
        self.threads.add(threading.get_ident())
        if self.killed.is_set():
            time.sleep(0.05)
            raise TimeoutError("replay did not answer")
        self.stored[rec.key] = len(rec.batch)


def test_a_dead_learner_ends_in_idle_until_it_answers_and_no_flown_transition_is_lost(
    emulated, tmp_path: Path, wait_until
) -> None:
    """Both remotes die two steps into an episode: that episode is flown to its end with the weights the
    actor has (nothing remote on its control thread, no weight refresh while an episode flies), then the
    rig holds idle, with no new episode, until the learner answers again; every transition is spooled
    meanwhile and reaches the replay exactly once afterwards."""
    emu, link, mocap = emulated  # the emulator's operator steadies the MAV before each episode
    env = RigEnv("tether/MAV-StringClimb-v0", link, mocap, confirm=emu.operator_go, max_episode_steps=STEPS)
    policy = LocalPolicy(23, 4, (16,))
    params = {k: v.numpy().copy() for k, v in policy.net.state_dict().items()}
    last = sorted(k for k in params if k.endswith("weight"))[-1]
    params[last][:] = 0.0  # the learner's policy: throttle down, servos centred (plus noise), so the MAV
    params[last.replace("weight", "bias")][:] = [-5.0, -5.0, 0.0, 0.0]  # hangs and nothing trips
    remote = Remote(PolicyWeights(1, params))
    spool = TransitionSpool(tmp_path, "rig0")
    sender = SpoolSender(spool, remote.send, retry_s=0.01)
    actor = HardwareActor(
        env, policy, ActionNoise(NoiseConfig(kind="gaussian", sigma=0.1), 1, 4, np.random.default_rng(0)),
        TransitionChunker(1, 23, 4, gamma=0.99, n_step=1, chunk_size=2, source="real", actor_id="rig0"),
        spool, sender, remote.get_if_newer, weights_timeout_s=0.2,
    )  # fmt: skip
    assert actor.refresh_weights() and policy.version == 1  # healthy: the learner's weights are in
    real_step, real_reset, real_hold, real_refresh = env.step, env.reset, env.hold_idle, actor.refresh_weights
    resets, holds, control_threads, refreshed_in_flight = [], [], set(), []
    in_flight = threading.Event()  # from an episode's reset to its last step

    def reset(**kw: object) -> tuple:
        resets.append(1)
        out = real_reset(**kw)
        in_flight.set()
        return out

    def step(action: np.ndarray) -> tuple:
        control_threads.add(threading.get_ident())
        out = real_step(action)
        if env._steps == 2 and len(resets) == 1:  # two steps into the first episode, both remotes die
            remote.killed.set()
        if out[2] or out[3]:
            in_flight.clear()
        return out

    def refresh() -> bool:
        refreshed_in_flight.append(in_flight.is_set())
        return real_refresh()

    env.step, env.reset = step, reset  # type: ignore[method-assign]
    env.hold_idle = lambda: holds.append(emu.arduino.channels()) or real_hold()  # type: ignore[method-assign]
    actor.refresh_weights = refresh  # type: ignore[method-assign]
    first = actor.run_episode()
    assert remote.killed.is_set() and first.steps == STEPS and first.safety is None  # flown to its end
    assert not actor.learner_reachable  # the refresh after it found no answer
    reports: list = []
    second = threading.Thread(target=lambda: reports.append(actor.run_episode()))
    second.start()
    wait_until(lambda: len(holds) >= 5, timeout=10.0)  # five periods (and weight waits) holding
    assert len(resets) == 1 and all(ppm == IDLE and not failsafe for ppm, failsafe in holds)
    assert sender.failures >= 1 and len(spool.pending()) >= 1  # the replay is down too: kept on disk
    remote.killed.clear()
    remote.never.set()  # the learner answers again: the next episode starts
    second.join(timeout=20.0)
    assert reports and reports[0].steps == STEPS and len(resets) == 2 and actor.learner_reachable
    total = first.steps + reports[0].steps
    assert sum(len(r.batch) for r in spool.records()) == total  # every transition is on disk
    assert sender.drain(timeout=5.0) and sum(remote.stored.values()) == total  # and delivered once
    assert sorted(remote.stored) == sorted(r.key for r in spool.records())
    assert refreshed_in_flight and not any(refreshed_in_flight)  # weights only between episodes
    assert control_threads and not control_threads & remote.threads  # nothing remote on the control thread
    actor.close()
