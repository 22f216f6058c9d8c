"""The rig actor: :class:`HardwareActor` as a Ray actor placed on the machine offering ``rig: 1``, and the
driver's handle on it.

Episodes fly in a thread of the actor process, so ``status``/``confirm``/``stop`` are answered meanwhile.
Transitions go through the local spool to one replay shard with their idempotency key (exactly once);
weights are pulled between episodes with a deadline on every remote call. Every episode's report is
appended to ``SPOOL_DIR/episodes.jsonl`` on the rig machine (the rig's learning curve, kept with its data;
a resumed run counts its episodes and real transitions on from the log).
"""

from __future__ import annotations

import contextlib
import logging
import tempfile
import threading
import time
from collections import Counter
from dataclasses import asdict
from pathlib import Path
from typing import Any, cast

import numpy as np
import ray
import torch

from actors.chunker import TransitionChunker
from actors.noise import ActionNoise
from actors.policy import LocalPolicy
from actors.rerun_log.config import RerunConfig
from actors.rerun_log.rig_scene import rig_logger
from distributed.config import ExperimentConfig, TaskConfig
from distributed.rig_config import RigConfig, check_single_frame, tilt_envelope_gap
from envs.mav.config import MavConfig
from hardware_actor.actor import EpisodeReport, HardwareActor
from hardware_actor.clock import RigClock
from hardware_actor.emulator.rig import EmulatorConfig, RigEmulator
from hardware_actor.episode_log import EpisodeLog
from hardware_actor.estop import EStop, default_stop_file
from hardware_actor.firmware.host import build
from hardware_actor.mocap.udp_source import UdpMocapSource
from hardware_actor.rig_env import RigEnv, RigStopped
from hardware_actor.safety import SafetyLimits
from hardware_actor.serial_link import SerialLink
from hardware_actor.spool import SpoolRecord, SpoolSender, TransitionSpool
from learner.batch import PolicyWeights

log = logging.getLogger(__name__)
CONFIRM_POLL_S = 0.1


def rig_task(cfg: ExperimentConfig) -> TaskConfig:
    """The task ``cfg.rig`` serves (``rig.task`` or the first); raises ``ValueError`` if there is none."""
    tasks = {t.task_name: t for t in cfg.all_tasks()}
    name = (cfg.rig.task if cfg.rig else None) or next(iter(tasks))
    if name not in tasks:
        raise ValueError(f"rig.task: no task {name!r} in this run (tasks: {sorted(tasks)})")
    check_single_frame(name, tasks[name].env.kwargs)
    if gap := tilt_envelope_gap(name, tasks[name].env.kwargs):
        log.warning(gap)
    return tasks[name]


class RigActor:
    """Owns the rig (or its emulator): mocap source, serial link, :class:`RigEnv`, spool and sender; logs
    every step into the run's recording under ``actors/<rig.actor_id>`` when given ``rerun_cfg``."""

    def __init__(
        self, task: TaskConfig, rig: RigConfig, shard: Any, store: Any, seed: int,
        rerun_cfg: RerunConfig | None = None,
    ) -> None:  # fmt: skip
        torch.set_num_threads(1)
        self.task_name, self.rig, self.shard, self.store = task.task_name, rig, shard, store
        self.stop_file = Path(rig.stop_file) if rig.stop_file else default_stop_file()
        self.estop = EStop(self.stop_file)  # tether rig stop on this machine, or stop() from the driver
        self._go, self._lock = threading.Event(), threading.Lock()
        self._thread: threading.Thread | None = None
        self.error: str | None = None
        self.estopped: str | None = None  # why the e-stop file stopped the flying
        self.episodes, self.steps, self.trips = 0, 0, Counter[str]()
        self.last: EpisodeReport | None = None
        self._parts = contextlib.ExitStack()
        try:
            self.hw = self._open(task, seed, rerun_cfg)
        except BaseException:
            self._parts.close()
            raise

    def _open(self, task: TaskConfig, seed: int, rerun_cfg: RerunConfig | None) -> HardwareActor:
        rig, parts, clock = self.rig, self._parts, RigClock(self.rig.time_scale)
        mocap = parts.enter_context(UdpMocapSource(port=0 if rig.emulate else rig.mocap_port, clock=clock))
        port, self._emulator = rig.serial_port, None
        if rig.emulate:
            lib = build(Path(parts.enter_context(tempfile.TemporaryDirectory(prefix="tether-rigfw-"))))
            emu_cfg = EmulatorConfig(mocap.address, rig.emulated_mav(), seed=seed, time_scale=rig.time_scale)
            self._emulator = parts.enter_context(RigEmulator(emu_cfg, lib))
            port = self._emulator.arduino.slave_path
        link = SerialLink(port, clock=clock, telemetry_timeout_s=rig.telemetry_timeout_s())
        parts.callback(link.close)
        mav = MavConfig.model_validate(task.env.kwargs.get("config") or {})
        env = RigEnv(
            task.env.id, link, mocap, config=mav, goal=task.env.kwargs.get("goal"), confirm=self._confirmed,
            auto_reset=rig.auto_reset, estop=self.estop, max_episode_steps=rig.max_episode_steps, clock=clock,
            limits=SafetyLimits(stale_s=rig.stale_mocap_s()),
        )  # fmt: skip
        spool = TransitionSpool(Path(rig.spool_dir), rig.actor_id)
        parts.callback(spool.close)
        if damage := spool.damage():
            log.warning(damage)
        self._episode_log = parts.enter_context(EpisodeLog(Path(rig.spool_dir) / "episodes.jsonl"))
        self.episodes, self.steps = self._episode_log.episodes, self._episode_log.steps  # a resumed run
        obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
        logger = None if rerun_cfg is None else rig_logger(rerun_cfg, rig.actor_id, mav, env.goal)
        hw = HardwareActor(
            env,
            LocalPolicy(obs_dim, act_dim, task.agent.actor_hidden),
            ActionNoise(rig.noise, 1, act_dim, np.random.default_rng(seed)),
            TransitionChunker(
                1,
                obs_dim,
                act_dim,
                gamma=task.agent.gamma,
                n_step=task.agent.n_step,
                chunk_size=rig.chunk_size,
                source="real",
                actor_id=rig.actor_id,
            ),
            spool,
            SpoolSender(spool, self._send),
            self._get_if_newer,
            weights_timeout_s=rig.weights_timeout_s,
            logger=logger,
        )
        parts.callback(hw.close)  # closed first: idles the rig and stops the sender
        return hw

    def _send(self, rec: SpoolRecord) -> None:
        """Deliver one spooled batch; real data ignores back-pressure (it is rare and expensive)."""
        ray.get(
            self.shard.insert.remote(self.task_name, rec.batch, key=rec.key), timeout=self.rig.call_timeout_s
        )

    def _get_if_newer(self, version: int) -> PolicyWeights | None:
        """Newer weights from the store, or None; every remote wait has the configured deadline."""
        timeout = self.rig.call_timeout_s
        offer = ray.get(self.store.get_if_newer.remote(self.task_name, version), timeout=timeout)
        return None if offer is None else ray.get(offer.ref, timeout=timeout)

    def _confirmed(self) -> bool:
        """The operator's go (:meth:`confirm`; on the emulator its stand-in steadies the MAV and goes),
        polled so the e-stop is seen."""
        if self._emulator is not None:
            return self._emulator.operator_go()
        go = self._go.wait(CONFIRM_POLL_S)
        self._go.clear()
        return go

    def _fly(self) -> None:
        try:
            self.hw.refresh_weights()  # the first episode already flies the learner's newest weights
            while not self.estop() and self.episodes < (self.rig.max_episodes or float("inf")):
                report = self.hw.run_episode()
                with self._lock:
                    self.episodes, self.steps = self.episodes + 1, self.steps + report.steps
                    self.last = report
                    if report.safety is not None:
                        self.trips[report.safety] += 1
                self._episode_log.append(report)
        except RigStopped:
            pass
        except Exception as exc:  # reported by status; a human decides when to fly again
            log.exception("rig episodes stopped")
            self.error = f"{type(exc).__name__}: {exc}"
        if self.stop_file.exists():
            self.estopped = f"{self.stop_file} exists (re-arm with: tether rig stop --clear)"
            log.warning("rig %s stopped by the e-stop: %s", self.rig.actor_id, self.estopped)

    def start(self) -> dict[str, Any]:
        """Start flying episodes in a thread (once); returns :meth:`status`."""
        if self._thread is None:
            self._thread = threading.Thread(target=self._fly, name="rig-episodes", daemon=True)
            self._thread.start()
        return self.status()

    def confirm(self) -> None:
        """The operator's go for the next episode (without ``auto_reset``)."""
        self._go.set()

    def status(self) -> dict[str, Any]:
        """Episodes, steps, safety trips and interventions, link faults, weight version, whether it holds
        idle for an unreachable learner, spool delivery and damage, error."""
        with self._lock:
            return {
                "actor_id": self.rig.actor_id,
                "flying": self._thread is not None and self._thread.is_alive(),
                "episodes": self.episodes,
                "steps": self.steps,
                "safety_trips": dict(self.trips),
                "interventions": dict(self.hw.env.safety.interventions),
                "link_faults": dict(self.hw.env.serial.faults),
                "holding_for_learner": not self.hw.learner_reachable,
                "version": self.hw.policy.version,
                "pending": len(self.hw.spool.pending()),
                "spool_corrupt": self.hw.spool.corrupt_records,
                "sent": self.hw.sender.sent,
                "send_failures": self.hw.sender.failures,
                "last_episode": None if self.last is None else asdict(self.last),
                "error": self.error,
                "estop": self.estopped,
            }

    def stop(self, timeout_s: float = 10.0) -> dict[str, Any]:
        """E-stop (the episode ends within one period), deliver the spool, idle and close; within
        ``timeout_s`` overall. Returns the final :meth:`status` with ``drained``."""
        deadline = time.monotonic() + timeout_s
        self.estop.trigger()
        if self._thread is not None:
            self._thread.join(timeout_s)
        drained = self.hw.sender.drain(max(0.0, deadline - time.monotonic()))
        status = {**self.status(), "drained": drained}
        self._parts.close()
        return status


RemoteRigActor = ray.remote(RigActor)


class RigHandle:
    """The driver's side: one rig actor (``max_restarts=0``: a human decides when to fly again), polled
    without blocking; if it dies the run goes on without it."""

    def __init__(
        self, cfg: ExperimentConfig, shard: Any, store: Any, rerun_cfg: RerunConfig | None = None
    ) -> None:
        assert cfg.rig is not None
        self.name = cfg.rig.actor_id
        handle = RemoteRigActor.options(
            num_cpus=0, resources={"rig": 1}, max_restarts=0, max_task_retries=0, name=f"rig-{self.name}"
        ).remote(rig_task(cfg), cfg.rig, shard, store, cfg.run.seed, rerun_cfg)
        self.actor = cast(Any, handle)  # Ray's types miss the methods of an undecorated actor class
        self._ref = self.actor.start.remote()
        self.last: dict[str, Any] = {"flying": False, "episodes": 0}
        self.dead: str | None = None

    @classmethod
    def launch(
        cls, cfg: ExperimentConfig, shard: Any, store: Any, rerun_cfg: RerunConfig | None = None
    ) -> RigHandle | None:
        """A handle if ``cfg.rig`` is set and enabled, else None. Always one shard, so its keys dedupe;
        ``rerun_cfg`` is the run's resolved rerun config (None: the rig does not log)."""
        return cls(cfg, shard, store, rerun_cfg) if cfg.rig is not None and cfg.rig.enabled else None

    def poll(self) -> dict[str, Any]:
        """The newest status the rig answered (never waits), with ``dead`` set once the actor died."""
        if self.dead is None and ray.wait([self._ref], timeout=0)[0]:
            try:
                status = ray.get(self._ref, timeout=0)
            except ray.exceptions.RayError as e:
                self.dead = f"{type(e).__name__}: {e}"[:300]
                log.error("rig actor %s died (%s); training goes on without it", self.name, type(e).__name__)
            else:
                if status["error"] and not self.last.get("error"):
                    log.error("rig actor %s stopped flying: %s", self.name, status["error"])
                self.last, self._ref = status, self.actor.status.remote()
        return {**self.last, "dead": self.dead}

    def stop(self, timeout_s: float) -> dict[str, Any]:
        """Stop the rig (bounded: ``timeout_s`` plus a little to close); returns its final status."""
        if self.dead is None:
            try:
                self.last = ray.get(self.actor.stop.remote(timeout_s), timeout=timeout_s + 5.0)
            except (ray.exceptions.RayError, ray.exceptions.GetTimeoutError) as e:
                log.warning("rig actor %s did not stop cleanly (%s)", self.name, type(e).__name__)
        return {**self.last, "dead": self.dead}
