"""``tether rig faults``: the rig's fault matrix, each row one fault flown on the emulator.

Every row flies the rig emulator (the envs.mav world, the real firmware core behind a pty, mocap over UDP)
with the real laptop stack (``RigEnv``, safety layer, serial link guard, spool) through one fault, then
checks the whole PPM trace the firmware put out against the action envelope
(:func:`hardware_actor.emulator.ppm_trace.envelope_violations`) and the row's own expectation. The laptop
stalls run the laptop as a separate process (``tether rig record``) that is frozen with SIGSTOP; the spool
rows deliver into a real replay shard; the e-stop row stops a ``tether train`` flight.

The emulated rows run rig time at ``TIME_SCALE`` (half) the wall's pace, laptop and emulator on one
:class:`hardware_actor.clock.RigClock`: every threshold (the 100 ms of stale mocap and telemetry, the
firmware's 300 ms) and every fault's duration holds in rig seconds as on the real rig, and a machine
shared with other jobs has twice the wall time to keep up (at 1 x, the rows tripped at load ~10).
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from actors.chunker import TransitionChunker
from actors.noise import ActionNoise, NoiseConfig
from actors.policy import LocalPolicy
from distributed.replay_config import ReplayConfig
from distributed.shard import ReplayShard
from envs.mav.layout import ACT_DIM, OBS_DIM
from hardware_actor.actor import EpisodeReport, HardwareActor, fly_to_spool
from hardware_actor.emulator.arduino import PpmSample
from hardware_actor.emulator.ppm_trace import envelope_violations
from hardware_actor.emulator.rig import EmulatorConfig, RigEmulator
from hardware_actor.estop import request_stop
from hardware_actor.mocap.wire import MocapFrame, encode
from hardware_actor.ros_bridge.launch import REPO_ROOT, free_port
from hardware_actor.safety import SafetyLimits
from hardware_actor.session import OpenRig, RigPorts, firmware_library, open_rig
from hardware_actor.spool import SpoolRecord, SpoolSender, TransitionSpool
from learner.batch import PolicyWeights

TASK = "tether/MAV-StringClimb-v0"
TIME_SCALE = 0.5  # rig seconds per wall second in the emulated rows
STEPS = 12  # control steps per episode at the task's 5 Hz
PERIOD_S = 0.2
LIMITS = SafetyLimits()
LAPTOP_FAULTS = frozenset(
    {"link_failsafe", "link_refused", "telemetry_lost", "control_stalled", "stale_mocap"}
)


@dataclass(frozen=True)
class Row:
    """One row of the matrix: the fault, what must happen, what did, and the data the verdict rests on."""

    fault: str
    expected: str
    observed: str
    passed: bool
    data: dict[str, Any] = field(default_factory=dict)


class Sway:
    """The scripted laptop policy: throttle down from the trim for three steps, then motors up and down by
    60 us in pairs of steps (so every reversal needs the envelope's hold), servos alternating by 20 us.
    The MAV hangs and swings on its string; it does not tumble."""

    def __init__(self) -> None:
        self.k = 0

    def __call__(self, obs: np.ndarray, obs_raw: np.ndarray) -> np.ndarray:
        k, self.k = self.k, self.k + 1
        motor = -1.0 if k < 3 else (0.3 if ((k - 3) // 2) % 2 == 0 else -0.3)
        servo = 0.1 if k % 2 else -0.1
        return np.array([motor, motor, servo, -servo])


def _armed_trace(trace: list[PpmSample]) -> list[PpmSample]:
    """The trace from the first moment the firmware was armed (it boots in failsafe)."""
    first = next((i for i, s in enumerate(trace) if not s.failsafe), len(trace))
    return trace[first:]


def _check_trace(trace: list[PpmSample]) -> tuple[list[str], bool]:
    """Envelope violations of the armed trace, and whether the firmware fell into failsafe in it."""
    armed = _armed_trace(trace)
    return envelope_violations(armed, LIMITS.envelope, LIMITS.neutral, PERIOD_S), any(
        s.failsafe for s in armed
    )


@contextmanager
def _emulated(lib: Path, seed: int = 0, estop: Callable[[], bool] = lambda: False) -> Iterator[OpenRig]:
    ports = RigPorts(emulate=True, firmware_lib=lib, seed=seed, time_scale=TIME_SCALE)
    with open_rig(ports, TASK, estop, max_episode_steps=STEPS) as rig:
        yield rig


def _fly(
    rig: OpenRig, spool_dir: Path, episodes: int = 1, hooks: dict[int, Callable[[], None]] | None = None
) -> list[EpisodeReport]:
    """Fly ``episodes`` with a fresh :class:`Sway` each into a spool; ``hooks[k]`` runs just before the
    k-th action of the flight."""
    hooks, step, reports = hooks or {}, [0], []
    spool = TransitionSpool(spool_dir, "faults")
    try:
        for _ in range(episodes):
            sway = Sway()

            def act(obs: np.ndarray, raw: np.ndarray, sway: Sway = sway) -> np.ndarray:
                if hook := hooks.get(step[0]):
                    hook()
                step[0] += 1
                return sway(obs, raw)

            reports += fly_to_spool(rig.env, act, spool, 1, source="real", chunk_size=4)
    finally:
        spool.close()
    return reports


def _describe(reports: list[EpisodeReport], violations: list[str], failsafe: bool, **extra: Any) -> str:
    episodes = ", ".join(f"{r.steps}/{STEPS} steps ({r.safety or 'no trip'})" for r in reports)
    more = "".join(f", {k} {v}" for k, v in extra.items())
    fs = "firmware failsafe" if failsafe else "firmware never failsafe"
    return f"{episodes}; {fs}; {len(violations)} envelope violations{more}"


def frames_dropped(n: int) -> Callable[[Path, Path], Row]:
    """``n`` command frames in a row lost on the serial line mid-episode."""

    def row(lib: Path, tmp: Path) -> Row:
        with _emulated(lib) as rig:
            assert rig.emulator is not None
            arduino = rig.emulator.arduino
            reports = _fly(rig, tmp / "spool", hooks={6: lambda: arduino.lose_frames(n)})
            time.sleep(0.1)
            violations, failsafe = _check_trace(list(arduino.trace))
            lost = arduino.frames_lost
        ok = reports[0].steps == STEPS and reports[0].safety is None and not failsafe and not violations
        return Row(
            f"{n} serial frame{'s' if n > 1 else ''} dropped in a row",
            "no trip: the 50 Hz keepalive covers it; episode completes; PPM inside the envelope",
            _describe(reports, violations, failsafe, lost=lost),
            ok and lost == n,
            {"reports": reports, "violations": violations, "failsafe": failsafe, "frames_lost": lost},
        )

    return row


def laptop_stall(stall_s: float) -> Callable[[Path, Path], Row]:
    """The whole laptop process frozen (SIGSTOP) for ``stall_s`` mid-episode; the laptop (this module's
    ``laptop`` command: the same ``open_rig`` stack as ``tether rig record``) runs in its own process."""

    def row(lib: Path, tmp: Path) -> Row:
        port = free_port()
        with RigEmulator(EmulatorConfig(("127.0.0.1", port), time_scale=TIME_SCALE), lib) as emu:
            cmd = [sys.executable, "-m", "deploy.rig.faults", "laptop", emu.arduino.slave_path, str(port)]
            laptop = subprocess.Popen(
                cmd, cwd=REPO_ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                text=True,
            )  # fmt: skip
            lines = _Lines(laptop, emu)
            assert laptop.stdin is not None
            laptop.stdin.write("y\n")  # the operator's go
            laptop.stdin.flush()
            _wait(lambda: len(_armed_trace(list(emu.arduino.trace))) >= 8, 60.0, "the episode under way")
            stopped_at = emu.clock.now()
            os.kill(laptop.pid, signal.SIGSTOP)
            emu.clock.sleep(stall_s)
            os.kill(laptop.pid, signal.SIGCONT)
            line, ended_at = lines.wait("episode 1:", 60.0)
            laptop.wait(timeout=30)
            trace = [s for s in emu.arduino.trace if s.t <= ended_at]  # the laptop's exit then fails safe
        violations, failsafe = _check_trace(trace)
        safety = line.rpartition("safety ")[2]
        idle_after_failsafe = _idle_after_first_failsafe([s for s in trace if s.t > stopped_at])
        if stall_s < 0.3 - 0.02 - 0.02:  # shorter than the watchdog less a keepalive period (and a margin)
            expected = "no trip: the firmware never sees 300 ms without a frame; the episode completes"
            ok = safety == "None" and not failsafe and not violations and f"{STEPS} steps" in line
        else:
            expected = (
                "firmware failsafe at 300 ms, latched: idle until the laptop re-arms; the laptop sees it and "
                "ends the episode (truncated); no full -> idle -> full"
            )
            ok = failsafe and idle_after_failsafe and safety in LAPTOP_FAULTS and not violations
        observed = f"{line!r}; {len(violations)} envelope violations; "
        observed += "firmware failsafe, " + (
            "idle held after it" if idle_after_failsafe else "LEFT idle after it"
        )
        if not failsafe:
            observed = f"{line!r}; {len(violations)} envelope violations; firmware never failsafe"
        return Row(
            f"laptop stalled {1000 * stall_s:.0f} ms", expected, observed, ok,
            {"line": line, "safety": safety, "failsafe": failsafe, "violations": violations,
             "idle_after_failsafe": idle_after_failsafe, "output": lines.text()},
        )  # fmt: skip

    return row


class _Lines:
    """The laptop process's output, each line stamped with the emulator's rig time when it arrived."""

    def __init__(self, proc: subprocess.Popen[str], emu: RigEmulator) -> None:
        self.got: list[tuple[float, str]] = []
        self._cond = threading.Condition()
        self._emu = emu
        threading.Thread(target=self._pump, args=(proc,), daemon=True).start()

    def _pump(self, proc: subprocess.Popen[str]) -> None:
        assert proc.stdout is not None
        for line in proc.stdout:
            with self._cond:
                self.got.append((self._emu.clock.now(), line.rstrip("\n")))
                self._cond.notify_all()

    def wait(self, prefix: str, timeout_s: float) -> tuple[str, float]:
        """The first line starting with ``prefix`` and its rig time; TimeoutError after ``timeout_s``."""
        with self._cond:
            found = lambda: next(((x, t) for t, x in self.got if x.startswith(prefix)), None)  # noqa: E731
            if not self._cond.wait_for(lambda: found() is not None, timeout_s):
                raise TimeoutError(f"the laptop printed no {prefix!r} line: {self.text()[-1000:]}")
            line = found()
            assert line is not None
            return line

    def text(self) -> str:
        with self._cond:
            return "\n".join(x for _, x in self.got)


def _idle_after_first_failsafe(trace: list[PpmSample]) -> bool:
    """True when, once the firmware fell into failsafe, the output never left idle again."""
    first = next((i for i, s in enumerate(trace) if s.failsafe), None)
    return first is not None and all(s.ppm == LIMITS.neutral for s in trace[first:])


def cable_cut(lib: Path, tmp: Path) -> Row:
    """The serial cable pulled for 0.6 s mid-episode, then plugged back; a second episode after it."""
    with _emulated(lib) as rig:
        assert rig.emulator is not None
        arduino, clock = rig.emulator.arduino, rig.emulator.clock

        def cut() -> None:
            arduino.cut.set()
            threading.Timer(clock.wall(0.6), arduino.cut.clear).start()

        reports = _fly(rig, tmp / "spool", episodes=2, hooks={6: cut})
        time.sleep(0.1)
        violations, failsafe = _check_trace(list(arduino.trace))
        faults = dict(rig.env.serial.faults)
    first, second = reports
    ok = first.safety == "telemetry_lost" and not first.terminated and failsafe and not violations
    ok = ok and second.steps == STEPS and second.safety is None
    return Row(
        "serial cable cut 0.6 s, then restored",
        "the laptop trips on the telemetry silence (truncated), the firmware fails safe at 300 ms; the next "
        "episode re-arms from idle and completes",
        _describe(reports, violations, failsafe, link_faults=faults),
        ok,
        {"reports": reports, "violations": violations, "failsafe": failsafe, "link_faults": faults},
    )


def mocap_stopped(lib: Path, tmp: Path) -> Row:
    """The Vicon stops streaming mid-episode."""
    with _emulated(lib) as rig:
        assert rig.emulator is not None
        emu = rig.emulator
        reports = _fly(rig, tmp / "spool", hooks={6: emu.pause_mocap.set})
        time.sleep(0.1)
        violations, failsafe = _check_trace(list(emu.arduino.trace))
    r = reports[0]
    ok = r.safety == "stale_mocap" and not r.terminated and r.steps < STEPS and not violations
    return Row(
        "mocap stopped",
        "stale_mocap trip within 100 ms + one period: idle, truncated (the critic bootstraps)",
        _describe(reports, violations, failsafe),
        ok,
        {"reports": reports, "violations": violations, "failsafe": failsafe},
    )


def future_datagram(lib: Path, tmp: Path) -> Row:
    """One mocap datagram stamped 1000 s in the future (a replayed or mis-clocked sender) mid-episode."""
    with _emulated(lib) as rig:
        assert rig.emulator is not None
        mocap = rig.env.mocap

        def inject() -> None:
            latest = mocap.latest()
            assert latest is not None
            frame = MocapFrame(10**9, latest.frame.stamp + 1000.0, latest.frame.values)
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
                sock.sendto(encode(frame), mocap.address)

        reports = _fly(rig, tmp / "spool", hooks={6: inject})
        time.sleep(0.1)
        violations, failsafe = _check_trace(list(rig.emulator.arduino.trace))
        jumps = mocap.dropped["clock_jump"]
    r = reports[0]
    ok = r.steps == STEPS and r.safety is None and jumps == 1 and not violations and not failsafe
    return Row(
        "one future-stamped mocap datagram",
        "the datagram is dropped (clock_jump), the stream is not locked out; the episode completes",
        _describe(reports, violations, failsafe, clock_jumps=jumps),
        ok,
        {"reports": reports, "violations": violations, "clock_jump": jumps},
    )


def _shard() -> ReplayShard:
    return ReplayShard({"mav": (OBS_DIM, ACT_DIM)}, ReplayConfig(capacity=10_000, min_size=1, persist=False))


def _deliver(spool_dir: Path, shard: ReplayShard) -> TransitionSpool:
    spool = TransitionSpool(spool_dir, "faults")
    sender = SpoolSender(spool, lambda rec: shard.insert("mav", rec.batch, key=rec.key), retry_s=0.01)
    assert sender.drain(timeout=10.0), "the spool did not drain into the replay"
    sender.close()
    return spool


def _fly_at_least(rig: OpenRig, spool_dir: Path, records: int) -> list[EpisodeReport]:
    """Episodes until the spool holds ``records`` records (a trip may cut an episode short)."""
    reports: list[EpisodeReport] = []
    while sum(r.steps for r in reports) < 4 * records:  # _fly spools 4 transitions a record
        reports += _fly(rig, spool_dir)
    return reports


def spool_byte_flipped(lib: Path, tmp: Path) -> Row:
    """A flipped byte inside one record of a flown spool (a bad sector), found when the spool reopens."""
    with _emulated(lib) as rig:
        reports = _fly_at_least(rig, tmp / "spool", 3)
    spool = TransitionSpool(tmp / "spool", "faults")
    records = list(spool.records())
    spool.close()
    path = tmp / "spool" / "transitions.spool"
    data = bytearray(path.read_bytes())
    victim = records[1]
    at = data.find(victim.batch.obs.tobytes()[:16])  # a byte inside the second record's payload
    data[at + 5] ^= 0x40
    path.write_bytes(bytes(data))
    shard = _shard()
    spool = _deliver(tmp / "spool", shard)
    kept, corrupt = list(spool.records()), spool.corrupt_records
    spool.close()
    stored = shard.tables["mav"].stats.inserted["real"]
    flown = sum(r.steps for r in reports)
    ok = corrupt == 1 and len(kept) == len(records) - 1 and stored == flown - len(victim.batch)
    return Row(
        "a flipped byte in the spool",
        "that record is skipped and counted; every other record is kept and reaches the replay once",
        f"{len(records)} records, {corrupt} corrupt, {len(kept)} kept; replay holds {stored} of {flown} "
        f"flown rows (the damaged record held {len(victim.batch)})",
        ok,
        {"records": len(records), "kept": len(kept), "corrupt": corrupt, "stored": stored, "flown": flown,
         "victim_rows": len(victim.batch)},
    )  # fmt: skip


def spool_wiped(lib: Path, tmp: Path) -> Row:
    """The spool folder wiped between two flights (a reinstalled laptop), then a resend after a lost ack."""
    shard = _shard()
    with _emulated(lib) as rig:
        first = _fly_at_least(rig, tmp / "spool", 2)
        old = _deliver(tmp / "spool", shard)
        old_keys = {r.key for r in old.records()}
        old.close()
        for f in (tmp / "spool").iterdir():
            f.unlink()
        second = _fly_at_least(rig, tmp / "spool", 2)
    new = _deliver(tmp / "spool", shard)
    new_keys = [r.key for r in new.records()]
    new.close()
    acks = tmp / "spool" / "acks.log"
    acks.write_text("".join(f"{k}\n" for k in new_keys[:-1]))  # the last ack never reached the disk
    _deliver(tmp / "spool", shard).close()
    stored, dupes = shard.tables["mav"].stats.inserted["real"], shard.duplicates
    flown = sum(r.steps for r in first + second)
    ok = stored == flown and dupes == 1 and not old_keys & set(new_keys)
    return Row(
        "spool folder wiped, then a resend",
        "the new spool draws a new epoch: no key collides with the replay's; the resend is dropped once",
        f"replay holds {stored} of {flown} flown rows; {dupes} duplicate dropped; "
        f"key overlap {len(old_keys & set(new_keys))}",
        ok,
        {"stored": stored, "flown": flown, "duplicates": dupes, "overlap": len(old_keys & set(new_keys))},
    )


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
    with _emulated(lib) as rig:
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
    violations, failsafe = _check_trace(trace)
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
        _wait(lambda: log.exists() and log.read_text().count("\n") >= 1, 120.0, "the rig's first episode")
        before = size()
        _wait(lambda: size() > before, 60.0, "a transition of the next episode")
        request_stop(stop_file)  # what `tether rig stop --stop-file` does (without its second of start-up)
        stopped = stop_file.stat().st_mtime  # when the stop file appeared
        _wait(lambda: _rig_status(run).get("flying") is False, 60.0, "the rig to stop flying")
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


def _wait(cond: Callable[[], object], timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not cond():
        if time.monotonic() > deadline:
            raise TimeoutError(f"fault matrix: timed out waiting for {what}")
        time.sleep(0.01)


ROWS: dict[str, Callable[[Path, Path], Row]] = {
    "drop1": frames_dropped(1),
    "drop2": frames_dropped(2),
    "drop5": frames_dropped(5),
    "stall150": laptop_stall(0.15),
    "stall400": laptop_stall(0.4),
    "cut": cable_cut,
    "mocap": mocap_stopped,
    "future": future_datagram,
    "spool_flip": spool_byte_flipped,
    "spool_wipe": spool_wiped,
    "estop_train": estop_during_train,
    "learner": learner_unreachable,
}


def run_rows(names: list[str] | None = None, lib: Path | None = None) -> list[Row]:
    """Run the named rows (default all), each in a fresh temporary folder."""
    lib = firmware_library(lib)
    rows = []
    for name in names or list(ROWS):
        with tempfile.TemporaryDirectory(prefix=f"tether-faults-{name}-") as tmp:
            rows.append(ROWS[name](lib, Path(tmp)))
    return rows


def table(rows: list[Row]) -> str:
    """The matrix as a markdown table: fault, expected, observed, verdict."""
    lines = ["| fault | expected | observed | |", "|---|---|---|---|"]
    lines += [f"| {r.fault} | {r.expected} | {r.observed} | {'pass' if r.passed else 'FAIL'} |" for r in rows]
    return "\n".join(lines)


def laptop(serial: str, mocap_port: int) -> None:
    """The laptop of the stall rows: one :class:`Sway` episode on the real ports, the operator's go on
    stdin; prints ``episode 1: ...`` when it ends."""
    with open_rig(
        RigPorts(serial=serial, mocap_port=mocap_port, time_scale=TIME_SCALE),
        TASK,
        lambda: False,
        max_episode_steps=STEPS,
    ) as rig:
        with tempfile.TemporaryDirectory(prefix="tether-faults-laptop-") as tmp:
            (report,) = _fly(rig, Path(tmp))
    print(report.line(1), flush=True)


if __name__ == "__main__":
    if sys.argv[1:2] == ["laptop"]:
        laptop(sys.argv[2], int(sys.argv[3]))
