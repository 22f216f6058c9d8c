"""The fault matrix's learner rows: the learner and replay unreachable mid-flight (the real
:class:`HardwareActor`), and ``tether rig stop`` during a ``tether train`` flight."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import threading
from pathlib import Path
from typing import Any

import numpy as np
import torch

from actors.chunker import TransitionChunker
from actors.noise import ActionNoise, NoiseConfig
from actors.policy import LocalPolicy
from deploy.rig.faults.flight import (
    LIMITS,
    STEPS,
    Row,
    check_trace,
    emulated,
    wait_for,
)
from envs.mav.layout import ACT_DIM, OBS_DIM
from hardware_actor.actor import EpisodeReport, HardwareActor
from hardware_actor.estop import request_stop
from hardware_actor.ros_bridge.launch import REPO_ROOT
from hardware_actor.spool import SpoolRecord, SpoolSender, TransitionSpool
from learner.batch import PolicyWeights


class _Learner:
    """The learner's weight store and the replay, as the rig actor sees them: after the first delivery
    both die (a weight call hangs, an insert fails) until :meth:`revive`."""

    def __init__(self, weights: PolicyWeights) -> None:
        self.weights = weights
        self.stored: dict[str, int] = {}  # idempotency key -> rows
        self.dead, self.back = threading.Event(), threading.Event()

    def get_if_newer(self, version: int) -> PolicyWeights | None:
        if self.dead.is_set():
            self.back.wait()  # a dead node: the call does not return
        return self.weights if version < self.weights.version else None

    def send(self, rec: SpoolRecord) -> None:
        if self.dead.is_set():
            raise ConnectionError("replay is down")
        self.stored.setdefault(rec.key, len(rec.batch))
        if not self.back.is_set():
            self.dead.set()  # the first delivery went through: now the learner and the replay go away

    def revive(self) -> None:
        self.dead.clear()
        self.back.set()


def _holding_policy() -> LocalPolicy:
    """A policy that pulls the throttle down and centres the servos: the MAV hangs, nothing trips."""
    policy = LocalPolicy(OBS_DIM, ACT_DIM, (16,))
    net = policy.net.state_dict()
    last_w = sorted(k for k in net if k.endswith("weight"))[-1]
    net[last_w].zero_()
    net[last_w.replace("weight", "bias")].copy_(torch.tensor([-5.0, -5.0, 0.0, 0.0]))
    return policy


def learner_unreachable(lib: Path, tmp: Path, outage_s: float = 2.0) -> Row:
    """The learner (weights) and the replay gone four steps into an episode, back ``outage_s`` after it
    ended; flown by the real :class:`HardwareActor`."""
    policy = _holding_policy()
    learner = _Learner(PolicyWeights(1, {k: v.numpy().copy() for k, v in policy.net.state_dict().items()}))
    with emulated(lib) as rig:
        assert rig.emulator is not None
        spool = TransitionSpool(tmp / "spool", "rig0")
        sender = SpoolSender(spool, learner.send, retry_s=0.05)
        actor = HardwareActor(
            rig.env, policy, ActionNoise(NoiseConfig(kind="gaussian", sigma=0.05), 1, ACT_DIM,
            np.random.default_rng(0)),
            TransitionChunker(1, OBS_DIM, ACT_DIM, gamma=0.99, n_step=1, chunk_size=4, source="real",
                              actor_id="rig0"),
            spool, sender, learner.get_if_newer, weights_timeout_s=0.2,
        )  # fmt: skip
        actor.refresh_weights()
        first = actor.run_episode()
        ended, reachable_after_first = rig.emulator.clock.now(), actor.learner_reachable
        reports: list[EpisodeReport] = []
        second = threading.Thread(target=lambda: reports.append(actor.run_episode()))
        second.start()
        rig.emulator.clock.sleep(outage_s)
        revived = rig.emulator.clock.now()
        learner.revive()
        second.join(timeout=30.0)
        drained = sender.drain(timeout=10.0)
        keys = sorted(r.key for r in spool.records())
        flown_rows = sum(len(r.batch) for r in spool.records())
        actor.close()
        spool.close()
        trace = list(rig.emulator.arduino.trace)
    violations, failsafe = check_trace(trace)
    held = all(s.ppm == LIMITS.neutral for s in trace if ended < s.t < revived)
    flew_after = any(s.ppm != LIMITS.neutral for s in trace if s.t > revived)
    flown = first.steps + sum(r.steps for r in reports)
    ok = first.steps == STEPS and first.safety is None and not reachable_after_first and held and flew_after
    ok = ok and bool(reports) and reports[0].steps == STEPS and drained and sorted(learner.stored) == keys
    ok = (
        ok
        and flown_rows == flown
        and sum(learner.stored.values()) == flown
        and not violations
        and not failsafe
    )
    return Row(
        "learner unreachable",
        "the episode in flight ends normally; the rig holds idle (no new episode) until the learner answers; "
        "every transition is spooled and reaches the replay once",
        f"episode 1 {first.steps}/{STEPS} steps ({first.safety or 'no trip'}); idle held for the "
        f"{outage_s:.0f} s outage: {held}; episode 2 after it: {[r.steps for r in reports]} steps; "
        f"replay holds {sum(learner.stored.values())} of {flown} rows; {len(violations)} envelope violations",
        ok,
        {"first": first, "second": reports, "held": held, "flew_after": flew_after, "drained": drained,
         "stored": sum(learner.stored.values()), "flown": flown, "violations": violations},
    )  # fmt: skip


def estop_during_train(lib: Path, tmp: Path) -> Row:
    """``tether rig stop`` on the rig machine while a ``tether train`` run flies the (emulated) rig: the
    stop file is written just after the rig spooled a transition, so an episode is in flight."""
    stop_file, spool, run = tmp / "STOP", tmp / "spool", tmp / "run"
    cmd = [
        sys.executable, "-m", "deploy.cli", "train", "--config", "mav_sim_real", "--max-seconds", "90",
        "--run-dir", str(run), "--rerun", "off",
        "--set", f"rig.spool_dir={spool}", "--set", f"rig.stop_file={stop_file}",
        "--set", "rig.max_episode_steps=25", "--set", "rig.chunk_size=1", "--set", "actors.num_actors=1",
        "--set", "actors.envs_per_actor=2", "--set", "replay.min_size=100",
    ]  # fmt: skip
    train = subprocess.Popen(cmd, cwd=REPO_ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    log, data = spool / "episodes.jsonl", spool / "transitions.spool"
    size = lambda: data.stat().st_size if data.exists() else 0  # noqa: E731
    try:
        wait_for(lambda: log.exists() and log.read_text().count("\n") >= 1, 120.0, "the rig's first episode")
        before = size()
        wait_for(lambda: size() > before, 60.0, "a transition of the next episode")
        request_stop(stop_file)  # what `tether rig stop --stop-file` does (without its second of start-up)
        stopped = stop_file.stat().st_mtime  # when the stop file appeared
        wait_for(lambda: _rig_status(run).get("flying") is False, 60.0, "the rig to stop flying")
        rows = [json.loads(x) for x in log.read_text().splitlines()]
    finally:
        train.send_signal(signal.SIGINT)
        out, _ = train.communicate(timeout=120)
    after = [r for r in rows if r["ended_at"] > stopped]  # episodes whose last step ended after the stop
    status = _rig_status(run)
    latency = after[0]["ended_at"] - stopped if after else 0.0  # a wall figure, printed only
    # the one in flight ends (on the e-stop, or on a trip in that same period); none starts after it. That
    # it ends at the tick of the period the stop fell in is test_hw_rig_env_clock's, on a manual clock; the
    # stop's wall latency is the rig latency benchmark's
    ok = len(after) <= 1 and status.get("flying") is False and str(stop_file) in (status.get("estop") or "")
    return Row(
        "tether rig stop during a tether train flight",
        "the episode in flight in the Ray rig actor ends on the stop (estop, truncated); no new episode "
        "until the stop file is cleared",
        (
            f"the episode in flight ended {1000 * latency:.0f} ms after the stop file "
            f"({after[0]['steps']} steps, safety {after[0]['safety']})"
            if after
            else "the stop landed between two episodes: the next one never started"
        )
        + f"; no episode after it; rig status: flying {status.get('flying')}, e-stop "
        + (
            "reported with the stop file" if str(stop_file) in (status.get("estop") or "") else "NOT reported"
        ),
        ok,
        {"rows": rows, "after": after, "latency_s": latency, "status": status, "tail": out[-3000:]},
    )


def _rig_status(run: Path) -> dict[str, Any]:
    """The rig's newest status in the run's ``metrics.jsonl`` (empty before there is one)."""
    path = run / "metrics.jsonl"
    rows = [json.loads(x) for x in path.read_text().splitlines() if x.strip()] if path.exists() else []
    return next((r["rig"] for r in reversed(rows) if r.get("rig")), {})
