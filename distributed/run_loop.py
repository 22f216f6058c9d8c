"""The learner loop of a training run, whatever its parts live in; one :class:`DDPGLearner` per task::

    sample from every shard -> update -> (every M updates) publish weights -> actors pull the newest

:class:`RunLoop` holds the loop, its limits, checkpoints and shutdown; its abstract hooks (``_wire`` ...
``_idle``) place the replay, weight store, actors and evaluations: Ray actors in
:class:`distributed.run.Trainer`, objects in this process in :class:`distributed.local_run.LocalTrainer`.
"""

from __future__ import annotations

import logging
import math
import signal
import threading
import time
from abc import ABC, abstractmethod
from pathlib import Path
from typing import Any

import torch

from actors.evaluate import EvalResult
from actors.rerun_log.viewer import how_to_open, resolve
from distributed.checkpoints import LearnerSnapshot, init_learners, snapshot_learners
from distributed.config import ExperimentConfig
from distributed.remote_health import REMOTE_ERRORS, RemoteGone, RemoteHealth
from distributed.rerun_learner import LearnerLogger, run_blueprint
from distributed.rig_actor import RigHandle
from distributed.run_checkpoint import check_run_dir, restore_run, write_run_checkpoint
from distributed.run_evaluation import fly_references, take_result
from distributed.run_summary import ReferenceEval, RunEnd, RunSummary, summarize, write_summary
from distributed.status import Progress, RunCounts, StatusClock, merge_replay_stats, run_snapshot
from distributed.task_state import TaskState, build_tasks
from learner.batch import PolicyWeights
from learner.ports import SampleSource

log = logging.getLogger("distributed.run")  # a run's log lines keep one name, whichever module logs


class RunLoop(ABC):
    """One training run in ``run_dir``; ``resume=True`` continues its checkpoint and replay on disk.
    ``init_from`` (a checkpoint directory) instead starts a new run from that checkpoint's networks and
    optimisers, with an empty replay: fine-tuning on a changed reward, or a curriculum across tasks."""

    REFRESH_S = 0.2  # how often the loop reads the replay's counts
    replay: SampleSource

    def __init__(
        self, cfg: ExperimentConfig, run_dir: Path, *, resume: bool = False, init_from: Path | None = None
    ) -> None:
        self.cfg, self.run_dir = cfg, Path(run_dir)
        check_run_dir(self.run_dir, resume, init_from)
        torch.set_num_threads(cfg.learner.threads(cfg.sim_actor_count()))  # the cores the actors leave
        self.tasks = build_tasks(cfg)
        if init_from is not None:
            init_learners(Path(init_from), {name: task.learner for name, task in self.tasks.items()})
            log.info("initialised from %s", init_from)
        self.run_dir.mkdir(parents=True, exist_ok=True)  # only once the config has been checked
        (self.run_dir / "config.json").write_text(cfg.model_dump_json(indent=1))
        self.updates = 0
        self.elapsed_before = 0.0
        self.env_steps_before = 0  # from the checkpoint: a resumed replay may count fewer (_env_steps)
        if resume:
            saved = restore_run(self.run_dir / "checkpoint", cfg, self.tasks)
            self.updates, self.elapsed_before = saved.updates, saved.elapsed_s
            self.env_steps_before = saved.env_steps
            versions = {n: t.learner.version for n, t in self.tasks.items()}
            log.info("resumed %s at versions %s", self.run_dir, versions)
        self.stop_event = threading.Event()
        self.diverged = False
        self.health = RemoteHealth(cfg.run.remote_grace_s)
        self.gone: str | None = None  # why the run stopped early, if a remote part was gone
        self.stop_reason = "stop requested"
        self.summary: RunSummary | None = None  # set once run() has ended, however it ended
        self.env_steps = 0  # as of the last read of the replay's counts
        self.last_eval: dict[str, float] = {}
        self.last_losses: dict[str, dict[str, float]] = {}

    # --- the hooks: where the replay, the weight store, the actors and the evaluations live ----------

    @abstractmethod
    def _wire(self) -> None:
        """Start the replay shards and the weight store, and set :attr:`replay`."""

    @abstractmethod
    def _launch_rig(self) -> RigHandle | None:
        """Start the hardware actor, if the config has a rig."""

    @abstractmethod
    def _start_actors(self, task: TaskState) -> None:
        """Start the task's sim actors."""

    @abstractmethod
    def _supervise(self, task: TaskState) -> None:
        """Restart the task's actors whose loop ended with an error."""

    @abstractmethod
    def _insert_demos(self, task: TaskState) -> None:
        """Insert the task's demo transitions into the replay."""

    @abstractmethod
    def _put_weights(self, task: str, weights: PolicyWeights) -> None:
        """Hand ``weights`` to the weight store."""

    @abstractmethod
    def _launch_eval(self, task: TaskState) -> Any:
        """Start evaluating the task's current policy; :meth:`_eval_outcome` reads the result."""

    @abstractmethod
    def _eval_outcome(self, task: TaskState) -> EvalResult | None:
        """The running evaluation's result; None while it runs, or if it failed (then it is dropped)."""

    @abstractmethod
    def _sync_replay(self, wait: bool) -> None:
        """fsync every shard's log; ``wait``: until done."""

    @abstractmethod
    def _stop_actors(self) -> None:
        """Stop every actor."""

    @abstractmethod
    def _idle(self) -> None:
        """Nothing to learn now: let the actors fill the replay meanwhile."""

    # --- the run ------------------------------------------------------------------------------------

    def run(self) -> dict[str, Any]:
        """Train until a limit, :meth:`stop` or Ctrl-C; always leaves ``RUN_DIR/checkpoint``."""
        self._start()
        previous_sigterm = self._stop_on_sigterm()
        self.t0 = time.monotonic()
        rc = self.cfg.run
        progress = Progress(self.run_dir, rc.max_env_steps, rc.progress_bar, rc.max_seconds)
        self.status_clock = StatusClock(self.cfg.run.status_every_s, self.t0, self.updates)
        self.last_ckpt = self.last_refresh = self.t0
        snapshot: dict[str, Any] = {}
        try:
            while not self.stop_event.is_set():
                snapshot = self._pass(progress) or snapshot
        except KeyboardInterrupt:
            log.warning("interrupted: writing the final checkpoint")
            self.stop_reason = "interrupted (Ctrl-C)"
        except RemoteGone as e:
            log.error("%s", e)
            self.gone = self.stop_reason = str(e)
        except FloatingPointError as e:  # a diverged learner: keep the last good checkpoint on disk
            self._diverged(e)
            raise
        except Exception as e:
            self.stop_reason = f"error: {type(e).__name__}: {e}"
            raise
        finally:
            log.info("stopping (%s)", self.stop_reason)
            snapshot = self._final_snapshot(snapshot)
            self._shutdown(progress)
            if previous_sigterm is not None:
                signal.signal(signal.SIGTERM, previous_sigterm)
            self.summary = self._summary()
            write_summary(self.summary)
        out = {**snapshot, "env_steps": self.env_steps, "updates": self.updates, "run_dir": str(self.run_dir)}
        return {**out, "gone": self.gone}

    def _pass(self, progress: Progress) -> dict[str, Any] | None:
        """One pass of the loop: learn, evaluate and supervise every task, and the status and checkpoint
        when due; the status snapshot if one was taken. A limit reached sets the stop event instead."""
        now = time.monotonic()
        if now - self.last_refresh >= self.REFRESH_S:
            self._refresh_replay()
            self.env_steps, self.last_refresh = self._env_steps(), now
        limit = self.cfg.run.limit_reached(self.env_steps, now - self.t0)
        if limit is not None:
            self.stop(limit)
            return None
        learned = False
        for task in self.tasks.values():
            self._supervise(task)
            if self._under_update_cap(task) and self._learn(task):
                learned = True
                self.updates += 1
            self._evaluate(task, now)
        snapshot = self._status(now, progress)
        if now - self.last_ckpt >= self.cfg.run.checkpoint_every_s:
            self._checkpoint(self.run_dir / "checkpoint", self._snapshot_learners(now))
            self.last_ckpt = now
        if not learned:  # replay fills up or the update ratio holds us back
            self._idle()
        return snapshot

    def _diverged(self, e: FloatingPointError) -> None:
        log.error("learner diverged (%s); %s keeps the last finite state", e, self.run_dir / "checkpoint")
        self.diverged = True
        self.stop_reason = f"learner diverged ({e}); the checkpoint holds the last finite state"

    def stop(self, reason: str = "stop requested") -> None:
        """Ask :meth:`run` to finish (thread-safe); ``reason`` is what its summary says."""
        self.stop_reason = reason
        self.stop_event.set()

    def _start(self) -> None:
        self._wire()
        self.rerun_cfg = resolve(self.cfg.rerun, self.run_dir)
        self.rerun = LearnerLogger(self.rerun_cfg, run_blueprint(self.cfg))
        log.info(how_to_open(self.cfg.rerun, self.rerun_cfg, self.run_dir))
        self.replay.refresh()  # the rows a resumed run restored
        self.steps_offset = max(self.env_steps_before - int(sum(self.replay.inserted.values())), 0)
        for task in self.tasks.values():
            task.cap_base = (task.learner.updates, self.replay.inserted.get(task.name, 0))
            self._store_demos(task)
            self._publish(task)
            self._start_actors(task)
        self.rig = self._launch_rig()

    def _store_demos(self, task: TaskState) -> None:
        if not task.demos:
            return
        self._insert_demos(task)
        rows = sum(len(b) for _, b in task.demos)
        log.info("%s: %d demo transitions from %s", task.name, rows, ", ".join(task.cfg.demos))

    def _actor_seed(self, task: TaskState, i: int) -> int:
        return self.cfg.run.seed * 10_007 + 97 * i + 7919 * task.restarts + int(self.elapsed_before)

    def _stop_on_sigterm(self) -> Any:
        """SIGTERM (a scheduler, ``kill``) stops the run like :meth:`stop`; set after ``ray.init``, which
        replaces any handler. Returns the one replaced (``None`` off the main thread: no signals there)."""
        if threading.current_thread() is not threading.main_thread():
            return None
        return signal.signal(signal.SIGTERM, lambda *_: self.stop("SIGTERM"))

    # --- learning -----------------------------------------------------------------------------------

    def _refresh_replay(self) -> None:
        try:
            self.replay.refresh()
        except REMOTE_ERRORS as e:
            self.health.failed("replay", e)

    def _env_steps(self) -> int:
        """Env steps: the replay's count, topped up to the checkpoint's (no log, a lost ``pruned.json``)."""
        return self.steps_offset + int(sum(self.replay.inserted.values()))

    def _under_update_cap(self, task: TaskState) -> bool:
        """``learner.updates_per_env_step`` per task, both counted from this process's start."""
        cap = self.cfg.learner.updates_per_env_step
        updates, env_steps = task.learner.updates, self.replay.inserted.get(task.name, 0)
        return cap is None or updates - task.cap_base[0] < cap * (env_steps - task.cap_base[1])

    def _learn(self, task: TaskState) -> bool:
        """One update for ``task`` if replay allows it; returns whether an update happened."""
        try:
            batch = self.replay.next_batch(task.name, task.cfg.agent.batch_size)
        except REMOTE_ERRORS as e:  # a shard restarting: it comes back with its data, ask again later
            self.health.failed("replay", e)
            return False
        self.health.ok("replay")
        if batch is None:
            return False
        steps = task.policy_steps
        result = task.learner.update(batch, actor=steps is None)
        actor_loss = steps.step(batch.obs) if steps is not None and result.actor_due else result.actor_loss
        if self.cfg.replay.prioritized:
            try:
                self.replay.update_priorities(task.name, batch.keys, result.td_abs)
            except REMOTE_ERRORS as e:  # those rows keep their old priority
                self.health.failed("replay", e)
        if task.learner.updates % self.cfg.learner.publish_every == 0:
            self._publish(task)
        self.last_losses[task.name] = {"critic_loss": result.critic_loss, "mean_q": result.mean_q}
        self.last_losses[task.name]["td_error"] = float(result.td_abs.mean())
        if actor_loss is not None:
            self.last_losses[task.name]["actor_loss"] = actor_loss
        return True

    def _publish(self, task: TaskState) -> None:
        """Broadcast the task's weights; a store that does not answer is skipped (the next publish, a
        newer version, tries again)."""
        try:
            self._put_weights(task.name, task.learner.publish())
        except REMOTE_ERRORS as e:
            self.health.failed("weight store", e)
        else:
            self.health.ok("weight store")

    def _evaluate(self, task: TaskState, now: float) -> None:
        """Take in the task's finished evaluation (``best/`` gets the weights it scored if they win), or
        start the next one when ``run.eval_every_s`` has passed."""
        if task.eval_ref is not None:
            result = self._eval_outcome(task)
            best = None if result is None else take_result(task, result, self.cfg.run.best_by)
            if best is not None:
                self._checkpoint(self.run_dir / "best", best)
        elif now - self.last_eval.get(task.name, -math.inf) >= self.cfg.run.eval_every_s:
            self.last_eval[task.name] = now
            task.eval_snapshot = self._snapshot_learners(now)  # what best/ keeps if this result wins
            task.eval_ref = self._launch_eval(task)

    # --- checkpoints and status ---------------------------------------------------------------------

    def _snapshot_learners(self, now: float) -> LearnerSnapshot:
        for task in self.tasks.values():  # a split learner's actor and its optimiser come home first
            if task.policy_steps is not None:
                task.policy_steps.sync()
        learners = {n: t.learner for n, t in self.tasks.items()}
        return snapshot_learners(
            learners, self._env_steps(), self.updates, self.elapsed_before + now - self.t0
        )

    def _checkpoint(self, directory: Path, snap: LearnerSnapshot) -> None:
        write_run_checkpoint(directory, self.cfg, self.tasks, snap)
        self._sync_replay(wait=False)

    def _status(self, now: float, progress: Progress) -> dict[str, Any] | None:
        """The status snapshot, shown and logged, if one is due."""
        rates = self.status_clock.rates(now, self.env_steps, self.updates)
        if rates is None:
            return None
        snapshot = self._snapshot(*rates)
        progress.update(self.env_steps, snapshot)
        self.rerun.log_snapshot(snapshot)
        return snapshot

    def _snapshot(self, steps_rate: float, upd_rate: float) -> dict[str, Any]:
        try:
            replay = merge_replay_stats(self.replay.stats())
        except REMOTE_ERRORS:
            replay = {}
        counts = RunCounts(self.env_steps, self.updates, steps_rate, upd_rate, self.health.failures)
        rig = self.rig.poll() if self.rig is not None else None
        return run_snapshot(counts, self.tasks, replay, self.last_losses, rig)

    # --- the end ------------------------------------------------------------------------------------

    def _final_snapshot(self, last: dict[str, Any]) -> dict[str, Any]:
        """The figures as the run ends, not as of the last status line (``last`` if a remote is gone)."""
        if self.gone:
            return last
        return self._snapshot(last.get("env_steps_per_s", 0.0), last.get("updates_per_s", 0.0))

    def _shutdown(self, progress: Progress) -> None:
        now = time.monotonic()
        self._stop_actors()
        if self.rig is not None:  # e-stop, then deliver its spool before the final checkpoint
            self.rig.stop(self.cfg.run.call_timeout_s)
        try:
            self.replay.refresh()
        except REMOTE_ERRORS as e:  # the checkpoint counts the env steps it last saw
            log.warning("replay did not answer at shutdown (%s)", type(e).__name__)
        if not self.diverged:
            try:
                self._checkpoint(self.run_dir / "checkpoint", self._snapshot_learners(now))
            except FloatingPointError as e:  # a split learner's half had diverged since the last sync
                self._diverged(e)
        self._sync_replay(wait=True)
        for task in self.tasks.values():
            if task.policy_steps is not None:
                task.policy_steps.close()
        progress.close()
        self.rerun.close()

    def _summary(self) -> RunSummary:
        """The run's summary; its ``compare_with`` references flown first (not after an error: the run's
        closing lines come first)."""
        elapsed = self.elapsed_before + time.monotonic() - self.t0  # the run's time, not the flights'
        failed = self.stop_reason.startswith(("error", "learner diverged")) or self.gone
        references: tuple[ReferenceEval, ...] = ()
        try:
            references = () if failed else fly_references(self.cfg.run, self.tasks)
        except KeyboardInterrupt:  # a second Ctrl-C skips the flights, never the summary
            log.warning("compare_with flights skipped (Ctrl-C)")
        inserted = {n: self.replay.inserted.get(n, 0) for n in self.tasks}
        ended = RunEnd(self.stop_reason, self.env_steps, self.updates, elapsed, inserted)
        return summarize(self.cfg, self.run_dir, self.tasks, ended, references)
