"""Wire a run: replay shards, weight store, sim actors, the central learner loop, checkpoints, evaluation.

The learner runs in the driver process (``tether train``), one :class:`DDPGLearner` per task::

    sample from every shard -> update -> (every M updates) ray.put weights -> actors pull the newest

:class:`Trainer` wires it over Ray; its ``_wire`` ... ``_idle`` hooks are all that
:class:`distributed.local_run.LocalTrainer` replaces to run the same loop in one process.
"""

from __future__ import annotations

import logging
import math
import signal
import threading
import time
import uuid
from pathlib import Path
from typing import Any

import ray
import torch
from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

from actors.evaluate import EvalResult
from actors.rerun_log.viewer import how_to_open, resolve
from distributed.actor_ports import RayShardSink, RayWeightSource
from distributed.checkpoints import (
    LearnerSnapshot,
    init_learners,
    load_run_checkpoint,
    save_run_checkpoint,
    snapshot_learners,
)
from distributed.cluster import start_ray
from distributed.config import ExperimentConfig
from distributed.demos import read_demos
from distributed.env_spec import env_spec
from distributed.evaluation import (
    EVAL_SEED_OFFSET,
    evaluate_policy,
    evaluate_remote,
    load_eval_scenarios,
    load_reference,
    selection_key,
)
from distributed.named_actor import NamedActor
from distributed.replay_client import ReplayClient
from distributed.rerun_learner import LearnerLogger, run_blueprint
from distributed.rig_actor import RigHandle
from distributed.rig_config import local_resources
from distributed.run_summary import BestEval, ReferenceEval, RunSummary, write_summary
from distributed.shard import ReplayShard
from distributed.sim_actor import RemoteSimActor
from distributed.status import Progress, merge_replay_stats
from distributed.task_state import TaskState
from distributed.weights import WeightStore, publish
from learner.batch import PolicyWeights
from learner.ddpg import DDPGLearner
from learner.ports import SampleSource

log = logging.getLogger(__name__)
RemoteShard = ray.remote(ReplayShard)
REMOTE_ERRORS = (ray.exceptions.RayError, ray.exceptions.GetTimeoutError)
RESTART_WINDOW_S = 15.0  # calls bouncing off one restarting actor process within this count once
RemoteWeightStore = ray.remote(WeightStore)


def held_run(run_dir: Path) -> str | None:
    """What of an earlier run ``run_dir`` holds (a checkpoint, replay segments), or None."""
    if (run_dir / "checkpoint").exists() or (run_dir / ".checkpoint.old").exists():
        return "a checkpoint"
    if any((run_dir / "replay").glob("shard-*/segment-*")):
        return "replay segments"
    return None


class RemoteGone(RuntimeError):
    """A remote part of the run failed every call for longer than ``run.remote_grace_s``."""


class RemoteHealth:
    """Per remote part (``replay``, ``weight store``): failed calls are counted and logged once per outage;
    a part that fails every call for longer than ``grace_s`` raises :class:`RemoteGone`."""

    def __init__(self, grace_s: float) -> None:
        self.grace_s = grace_s
        self.failures: dict[str, int] = {}
        self._down_since: dict[str, float] = {}

    def failed(self, part: str, exc: BaseException) -> None:
        """Count a failed call to ``part``; raise :class:`RemoteGone` once its outage outlasts the grace."""
        now = time.monotonic()
        self.failures[part] = self.failures.get(part, 0) + 1
        since = self._down_since.setdefault(part, now)
        if since == now:
            log.warning("%s did not answer (%s); retrying or skipping", part, type(exc).__name__)
        if now - since > self.grace_s:
            raise RemoteGone(
                f"the {part} has not answered for {now - since:.0f} s (run.remote_grace_s = "
                f"{self.grace_s:g}): stopping; the checkpoint keeps the run for --resume"
            )

    def ok(self, part: str) -> None:
        """A call to ``part`` succeeded: its outage, if any, is over."""
        if self._down_since.pop(part, None) is not None:
            log.warning("%s answers again (%d failed calls so far)", part, self.failures[part])


class Trainer:
    """One training run in ``run_dir``; ``resume=True`` continues its checkpoint and replay on disk.
    ``init_from`` (a checkpoint directory) instead starts a new run from that checkpoint's networks and
    optimisers, with an empty replay: fine-tuning on a changed reward, or a curriculum across tasks."""

    REFRESH_S = 0.2  # how often the loop reads the replay's counts
    replay: SampleSource

    def __init__(
        self, cfg: ExperimentConfig, run_dir: Path, *, resume: bool = False, init_from: Path | None = None
    ) -> None:
        if resume and init_from is not None:
            raise ValueError("--resume and --init-from exclude each other: resume continues a run")
        self.cfg, self.run_dir = cfg, Path(run_dir)
        if not resume and held_run(self.run_dir):
            raise ValueError(
                f"{self.run_dir} already holds a run ({held_run(self.run_dir)}): continue it with --resume, "
                "or give a new --run-dir (a new run never restores an old run's replay)"
            )
        torch.set_num_threads(cfg.learner.threads(cfg.sim_actor_count()))  # the cores the actors leave
        self.tasks: dict[str, TaskState] = {}
        for i, tc in enumerate(cfg.all_tasks()):
            spec = env_spec(tc)
            if cfg.run.best_by == "success" and not spec.reports_success:
                raise ValueError(f"run.best_by: success, but {tc.env.id} reports no info['success']")
            learner = DDPGLearner(spec.obs_dim, spec.act_dim, tc.agent, cfg.run.seed + i, spec.reward_weights)
            demos, scenarios = read_demos(tc.demos, spec), load_eval_scenarios(tc)
            self.tasks[tc.task_name] = TaskState(
                tc, tc.task_name, learner, spec, demos=demos, scenarios=scenarios,
                reference=load_reference(tc, spec),
            )  # fmt: skip
        if init_from is not None:
            init_learners(Path(init_from), {name: task.learner for name, task in self.tasks.items()})
            log.info("initialised from %s", init_from)
        self.run_dir.mkdir(parents=True, exist_ok=True)  # only once the config has been checked
        (self.run_dir / "config.json").write_text(cfg.model_dump_json(indent=1))
        self.updates = 0
        self.elapsed_before = 0.0
        self.env_steps_before = 0  # from the checkpoint: a resumed replay may count fewer (_env_steps)
        if resume:
            self._restore()
        self.stop_event = threading.Event()
        self.diverged = False
        self.health = RemoteHealth(cfg.run.remote_grace_s)
        self.gone: str | None = None  # why the run stopped early, if a remote part was gone
        self.stop_reason = "stop requested"
        self.summary: RunSummary | None = None  # set once run() has ended, however it ended

    def _store_demos(self, task: TaskState) -> None:
        if not task.demos:
            return
        self._insert_demos(task)
        rows = sum(len(b) for _, b in task.demos)
        log.info("%s: %d demo transitions from %s", task.name, rows, ", ".join(task.cfg.demos))

    def _restore(self) -> None:
        states, meta = load_run_checkpoint(self.run_dir / "checkpoint")
        for name, task in self.tasks.items():
            if name not in states:
                raise ValueError(f"--resume: checkpoint has no learner for task {name!r}")
            task.learner.load_state_dict(states[name])
            saved = meta["tasks"][name]
            basis = (saved.get("best_by", "return"), saved.get("eval_scenarios"))
            if basis == (self.cfg.run.best_by, task.cfg.eval_scenarios):  # else best/ restarts its search
                task.best_return = saved.get("best_return") or -math.inf
                task.best_key = tuple(saved.get("best_key") or (task.best_return,))
                if saved.get("best_at") is not None:
                    task.best_at = (int(saved["best_at"][0]), float(saved["best_at"][1]))
        self.updates = int(meta.get("updates", 0))
        self.elapsed_before = float(meta.get("elapsed_s", 0.0))
        self.env_steps_before = int(meta.get("env_steps", 0))
        log.info(
            "resumed %s at versions %s", self.run_dir, {n: t.learner.version for n, t in self.tasks.items()}
        )

    # --- wiring -------------------------------------------------------------------------------------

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

    def _actor_seed(self, task: TaskState, i: int) -> int:
        return self.cfg.run.seed * 10_007 + 97 * i + 7919 * task.restarts + int(self.elapsed_before)

    # --- the Ray hooks (LocalTrainer replaces them) -------------------------------------------------

    def _wire(self) -> None:
        """Start Ray, the replay shards, the weight store and the learner's replay client."""
        start_ray(self.cfg.cluster, local_resources(self.cfg.rig))
        rc = self.cfg.replay
        specs = {n: t.spec.table() for n, t in self.tasks.items()}
        # the replay (and its files) and the weight store live on the driver's node, wherever Ray starts
        here = NodeAffinitySchedulingStrategy(ray.get_runtime_context().get_node_id(), soft=True)
        # named, so that sim actors take them by name (see distributed/named_actor.py); unique per run
        self.actor_names = [f"tether-{uuid.uuid4().hex[:12]}-{part}" for part in ("weights", "shard")]
        # Ray actor handles are Any: Ray's types do not cover the methods of an undecorated actor class
        self.shards: list[Any] = [
            RemoteShard.options(
                num_cpus=0,
                max_restarts=-1,
                max_task_retries=0,
                name=f"{self.actor_names[1]}-{k}",
                scheduling_strategy=here,
            ).remote(
                specs,
                rc,
                shard=k,
                persist_dir=str(self.run_dir / "replay" / f"shard-{k}"),
                seed=self.cfg.run.seed,
            )
            for k in range(rc.shards)
        ]
        self.store = RemoteWeightStore.options(
            num_cpus=0, max_restarts=-1, name=self.actor_names[0], scheduling_strategy=here
        ).remote()
        run, prefetch = self.cfg.run, self.cfg.learner.prefetch_batches
        self.replay = ReplayClient(self.shards, rc, run.call_timeout_s, seed=run.seed, prefetch=prefetch)

    def _launch_rig(self) -> RigHandle | None:
        return RigHandle.launch(self.cfg, self.shards[0], self.store, self.rerun_cfg)  # None: no rig

    def _start_actors(self, task: TaskState) -> None:
        for i in range(task.cfg.actors.num_actors):
            task.actors.append(self._make_actor(task, i))
            task.runs[i] = task.actors[i].run.remote()

    def _make_actor(self, task: TaskState, i: int) -> Any:
        namespace = ray.get_runtime_context().namespace
        shard = NamedActor(f"{self.actor_names[1]}-{i % len(self.shards)}", namespace)
        return RemoteSimActor.options(
            num_cpus=task.cfg.actors.cpus_per_actor, max_restarts=-1, max_task_retries=0, max_concurrency=4
        ).remote(
            task.cfg,
            f"{task.name}-sim-{i}",
            RayShardSink(shard, task.name, task.cfg.actors.max_inflight_inserts),
            RayWeightSource(NamedActor(self.actor_names[0], namespace), task.name),
            self._actor_seed(task, i),
            self.rerun_cfg,
        )

    def _insert_demos(self, task: TaskState) -> None:
        timeout = self.cfg.run.call_timeout_s
        ray.get([self.shards[0].insert.remote(task.name, b, key) for key, b in task.demos], timeout=timeout)

    def _put_weights(self, task: str, weights: PolicyWeights) -> None:
        publish(self.store, task, weights, self.cfg.run.call_timeout_s)

    def _launch_eval(self, task: TaskState) -> Any:
        """Start evaluating the task's current policy; :meth:`_eval_outcome` reads the result."""
        weights = ray.put(task.learner.policy_weights())
        run = self.cfg.run
        return evaluate_remote.remote(
            task.cfg, weights, run.eval_episodes, run.seed + EVAL_SEED_OFFSET, task.scenarios
        )

    def _eval_outcome(self, task: TaskState) -> EvalResult | None:
        """The running evaluation's result; None while it runs, or if it failed (then it is dropped)."""
        ready, _ = ray.wait([task.eval_ref], timeout=0)
        if not ready:
            return None
        try:
            result: EvalResult = ray.get(task.eval_ref, timeout=self.cfg.run.call_timeout_s)
        except ray.exceptions.RayError as e:
            log.warning("evaluation of %s failed: %s", task.name, e)
            task.eval_ref = task.eval_snapshot = None
            return None
        return result

    def _sync_replay(self, wait: bool) -> None:
        """fsync every shard's log; ``wait``: until done (a shard that cannot loses its last interval)."""
        refs = [shard.sync.remote() for shard in self.shards]
        if not wait:
            return
        try:
            ray.get(refs, timeout=self.cfg.run.call_timeout_s)
        except REMOTE_ERRORS as e:
            log.warning("a replay shard did not sync at shutdown (%s)", type(e).__name__)

    def _stop_actors(self) -> None:
        for actor in [a for t in self.tasks.values() for a in t.actors]:
            actor.stop.remote()
        refs = [r for t in self.tasks.values() for r in t.runs.values()]
        ray.wait(refs, num_returns=len(refs), timeout=self.cfg.run.call_timeout_s)

    def _idle(self) -> None:
        """Nothing to learn now: the actors fill the replay meanwhile."""
        time.sleep(0.005)

    def _publish(self, task: TaskState) -> None:
        """Broadcast the task's weights; a store that does not answer is skipped (the next publish, a
        newer version, tries again)."""
        try:
            self._put_weights(task.name, task.learner.publish())
        except REMOTE_ERRORS as e:
            self.health.failed("weight store", e)
        else:
            self.health.ok("weight store")

    def _supervise(self, task: TaskState) -> None:
        """Restart actors whose loop ended with an error (env exception, killed process)."""
        if not task.runs:
            return
        refs = list(task.runs.values())
        done, _ = ray.wait(refs, num_returns=len(refs), timeout=0)
        for ref in done:
            i = next(k for k, r in task.runs.items() if r == ref)
            try:
                ray.get(ref, timeout=self.cfg.run.call_timeout_s)
                continue  # a clean return only happens at shutdown
            except ray.exceptions.ActorUnavailableError:
                # Ray is restarting the process (killed, crashed): calls bounce until it is up, and they
                # count as one restart however many bounce within RESTART_WINDOW_S
                now = time.monotonic()
                if now - task.unavailable_since.get(i, -math.inf) > RESTART_WINDOW_S:
                    task.unavailable_since[i] = now
                    task.restarts += 1
                task.runs[i] = task.actors[i].run.remote()
                continue
            except ray.exceptions.ActorDiedError as e:
                log.warning("actor %s-sim-%d died (%s); starting a new one", task.name, i, type(e).__name__)
                task.actors[i] = self._make_actor(task, i)
            except REMOTE_ERRORS as e:
                log.warning(
                    "actor %s-sim-%d failed (%s); restarting its loop", task.name, i, type(e).__name__
                )
            task.restarts += 1
            task.runs[i] = task.actors[i].run.remote()

    # --- learner loop -------------------------------------------------------------------------------

    def _env_steps(self) -> int:
        """Env steps: the replay's count, topped up to the checkpoint's (no log, a lost ``pruned.json``)."""
        return self.steps_offset + int(sum(self.replay.inserted.values()))

    def _under_update_cap(self, task: TaskState) -> bool:
        """``learner.updates_per_env_step`` per task, both counted from this process's start."""
        cap = self.cfg.learner.updates_per_env_step
        updates, env_steps = task.learner.updates, self.replay.inserted.get(task.name, 0)
        return cap is None or updates - task.cap_base[0] < cap * (env_steps - task.cap_base[1])

    def _learn(self, task: TaskState, env_steps: int) -> bool:
        """One update for ``task`` if replay allows it; returns whether an update happened."""
        try:
            batch = self.replay.next_batch(task.name, task.cfg.agent.batch_size)
        except REMOTE_ERRORS as e:  # a shard restarting: it comes back with its data, ask again later
            self.health.failed("replay", e)
            return False
        self.health.ok("replay")
        if batch is None:
            return False
        result = task.learner.update(batch)
        if self.cfg.replay.prioritized:
            try:
                self.replay.update_priorities(task.name, batch.keys, result.td_abs)
            except REMOTE_ERRORS as e:  # those rows keep their old priority
                self.health.failed("replay", e)
        if task.learner.updates % self.cfg.learner.publish_every == 0:
            self._publish(task)
        self.last_losses[task.name] = {"critic_loss": result.critic_loss, "mean_q": result.mean_q}
        self.last_losses[task.name]["td_error"] = float(result.td_abs.mean())
        if result.actor_loss is not None:
            self.last_losses[task.name]["actor_loss"] = result.actor_loss
        return True

    def _evaluate(self, task: TaskState, now: float) -> None:
        if task.eval_ref is not None:
            result = self._eval_outcome(task)
            if result is None:
                return
            task.eval_ref, evaluated, task.eval_snapshot = None, task.eval_snapshot, None
            task.eval_return = result.mean_return
            task.eval_success, task.eval_survival = result.success_rate, result.survival_rate
            key = selection_key(result, self.cfg.run.best_by)
            if key > task.best_key and evaluated is not None:  # best/: the weights that were scored
                task.best_key, task.best_return = key, result.mean_return
                task.best_at = (evaluated.env_steps, evaluated.elapsed_s)
                self._checkpoint(self.run_dir / "best", evaluated)
        elif now - self.last_eval.get(task.name, -math.inf) >= self.cfg.run.eval_every_s:
            self.last_eval[task.name] = now
            task.eval_snapshot = self._snapshot_learners(now)  # what best/ keeps if this result wins
            task.eval_ref = self._launch_eval(task)

    def _snapshot_learners(self, now: float) -> LearnerSnapshot:
        learners = {n: t.learner for n, t in self.tasks.items()}
        return snapshot_learners(
            learners, self._env_steps(), self.updates, self.elapsed_before + now - self.t0
        )

    def _checkpoint(self, directory: Path, snap: LearnerSnapshot) -> None:
        meta = {
            "config": self.cfg.model_dump(mode="json"),
            "updates": snap.updates,
            "env_steps": snap.env_steps,
            "elapsed_s": snap.elapsed_s,
            "tasks": {
                n: {
                    "env_id": t.cfg.env.id,
                    "obs_dim": t.spec.obs_dim,
                    "act_dim": t.spec.act_dim,
                    "reward_weights": t.spec.reward_weights,
                    "version": snap.states[n]["version"],
                    "best_return": t.best_return if math.isfinite(t.best_return) else None,
                    "best_key": list(t.best_key) if math.isfinite(t.best_key[0]) else None,
                    "best_by": self.cfg.run.best_by,
                    "best_at": None if t.best_at is None else list(t.best_at),
                    "eval_scenarios": t.cfg.eval_scenarios,
                    "eval_return": t.eval_return,
                    "eval_success": t.eval_success,
                    "eval_survival": t.eval_survival,
                }
                for n, t in self.tasks.items()
            },
        }
        save_run_checkpoint(directory, snap.states, meta)
        self._sync_replay(wait=False)

    def _snapshot(self, env_steps: int, now: float, steps_rate: float, upd_rate: float) -> dict[str, Any]:
        try:
            replay = merge_replay_stats(self.replay.stats())
        except REMOTE_ERRORS:
            replay = {}
        tasks = {}
        for n, t in self.tasks.items():
            st = replay.get(n, {"size": {}, "actor_versions": {}, "sampled": {}})
            tasks[n] = {
                "replay_size": st["size"],
                "sampled": st["sampled"],
                "version": t.learner.version,
                "updates": t.learner.updates,
                "policy_lag": {a: t.learner.version - v for a, v in st["actor_versions"].items()},
                "eval_return": t.eval_return,
                "eval_success": t.eval_success,
                "eval_survival": t.eval_survival,
                "best_return": t.best_return if math.isfinite(t.best_return) else None,
                "actor_restarts": t.restarts,
                **self.last_losses.get(n, {}),
            }
        return {
            "env_steps": env_steps,
            "updates": self.updates,
            "env_steps_per_s": steps_rate,
            "updates_per_s": upd_rate,
            "tasks": tasks,
            "remote_failures": dict(self.health.failures),
            **({"rig": self.rig.poll()} if self.rig is not None else {}),
        }

    def _limit_reached(self, env_steps: int, now: float) -> str | None:
        """Which of ``run.max_env_steps`` / ``run.max_seconds`` the run has reached, if one."""
        rc = self.cfg.run
        if rc.max_env_steps is not None and env_steps >= rc.max_env_steps:
            return f"reached max_env_steps={rc.max_env_steps}"
        if rc.max_seconds is not None and now - self.t0 >= rc.max_seconds:
            return f"reached max_seconds={rc.max_seconds:g}"
        return None

    def run(self) -> dict[str, Any]:
        """Train until a limit, :meth:`stop` or Ctrl-C; always leaves ``RUN_DIR/checkpoint``."""
        rc = self.cfg.run
        self._start()
        previous_sigterm = self._stop_on_sigterm()
        self.t0 = time.monotonic()
        self.last_eval: dict[str, float] = {}
        self.last_losses: dict[str, dict[str, float]] = {}
        progress = Progress(self.run_dir, rc.max_env_steps, rc.progress_bar)
        last_status = last_ckpt = last_refresh = self.t0
        status_steps, status_updates = 0, self.updates
        env_steps, snapshot = 0, {}
        try:
            while not self.stop_event.is_set():
                now = time.monotonic()
                if now - last_refresh >= self.REFRESH_S:
                    try:
                        self.replay.refresh()
                    except REMOTE_ERRORS as e:
                        self.health.failed("replay", e)
                    env_steps = self._env_steps()
                    last_refresh = now
                limit = self._limit_reached(env_steps, now)
                if limit is not None:
                    self.stop_reason = limit
                    break
                learned = False
                for task in self.tasks.values():
                    self._supervise(task)
                    if self._under_update_cap(task) and self._learn(task, env_steps):
                        learned = True
                        self.updates += 1
                    self._evaluate(task, now)
                if now - last_status >= rc.status_every_s:
                    dt = now - last_status
                    rates = ((env_steps - status_steps) / dt, (self.updates - status_updates) / dt)
                    snapshot = self._snapshot(env_steps, now, *rates)
                    progress.update(env_steps, snapshot)
                    self.rerun.log_snapshot(snapshot)
                    last_status, status_steps, status_updates = now, env_steps, self.updates
                if now - last_ckpt >= rc.checkpoint_every_s:
                    self._checkpoint(self.run_dir / "checkpoint", self._snapshot_learners(now))
                    last_ckpt = now
                if not learned:  # replay fills up or the update ratio holds us back
                    self._idle()
        except KeyboardInterrupt:
            log.warning("interrupted: writing the final checkpoint")
            self.stop_reason = "interrupted (Ctrl-C)"
        except RemoteGone as e:
            log.error("%s", e)
            self.gone = self.stop_reason = str(e)
        except FloatingPointError as e:  # a diverged learner: keep the last good checkpoint on disk
            log.error("learner diverged (%s); %s keeps the last finite state", e, self.run_dir / "checkpoint")
            self.diverged = True
            self.stop_reason = f"learner diverged ({e}); the checkpoint holds the last finite state"
            raise
        except Exception as e:
            self.stop_reason = f"error: {type(e).__name__}: {e}"
            raise
        finally:
            log.info("stopping (%s)", self.stop_reason)
            snapshot = self._final_snapshot(env_steps, snapshot)
            self._shutdown(progress)
            if previous_sigterm is not None:
                signal.signal(signal.SIGTERM, previous_sigterm)
            self.summary = self._summary(env_steps, self._fly_references())
            write_summary(self.summary)
        out = {**snapshot, "env_steps": env_steps, "updates": self.updates, "run_dir": str(self.run_dir)}
        return {**out, "gone": self.gone}

    def _final_snapshot(self, env_steps: int, last: dict[str, Any]) -> dict[str, Any]:
        """The figures as the run ends, not as of the last status line (``last`` if a remote is gone)."""
        if self.gone:
            return last
        rates = (last.get("env_steps_per_s", 0.0), last.get("updates_per_s", 0.0))
        return self._snapshot(env_steps, time.monotonic(), *rates)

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
            self._checkpoint(self.run_dir / "checkpoint", self._snapshot_learners(now))
        self._sync_replay(wait=True)
        progress.close()
        self.rerun.close()

    def _stop_on_sigterm(self) -> Any:
        """SIGTERM (a scheduler, ``kill``) stops the run like :meth:`stop`; set after ``ray.init``, which
        replaces any handler. Returns the one replaced (``None`` off the main thread: no signals there)."""
        if threading.current_thread() is not threading.main_thread():
            return None
        return signal.signal(signal.SIGTERM, lambda *_: self.stop("SIGTERM"))

    def stop(self, reason: str = "stop requested") -> None:
        """Ask :meth:`run` to finish (thread-safe); ``reason`` is what its summary says."""
        self.stop_reason = reason
        self.stop_event.set()

    def _fly_references(self) -> tuple[ReferenceEval, ...]:
        """Each task's ``compare_with`` policy on the task's own evaluation, once the run has stopped (not
        after an error: the run's closing lines come first)."""
        if self.stop_reason.startswith(("error", "learner diverged")) or self.gone:
            return ()
        rc, out = self.cfg.run, []
        for name, task in self.tasks.items():
            if task.reference is None or task.cfg.compare_with is None:
                continue
            log.info("flying %s on %s's evaluation", task.cfg.compare_with, name)
            result = evaluate_policy(
                task.cfg, task.reference, rc.eval_episodes, rc.seed + EVAL_SEED_OFFSET, task.scenarios
            )
            value = selection_key(result, rc.best_by)[0]
            out.append(ReferenceEval(name, task.cfg.compare_with, rc.best_by, value, result.mean_return))
        return tuple(out)

    def _summary(self, env_steps: int, references: tuple[ReferenceEval, ...] = ()) -> RunSummary:
        best = tuple(
            BestEval(n, self.cfg.run.best_by, t.best_key[0], t.best_return, *t.best_at)
            for n, t in self.tasks.items()
            if t.best_at is not None
        )
        checkpoint, best_dir = self.run_dir / "checkpoint", self.run_dir / "best"
        has = {d: (d / "meta.json").is_file() for d in (checkpoint, best_dir)}
        evaluated = best_dir if has[best_dir] else checkpoint if has[checkpoint] else None
        saved = self.cfg.rerun.mode == "save"
        return RunSummary(
            run_dir=str(self.run_dir),
            stop_reason=self.stop_reason,
            env_steps=env_steps,
            updates=self.updates,
            elapsed_s=self.elapsed_before + time.monotonic() - self.t0,
            checkpoint=str(checkpoint) if has[checkpoint] else None,
            best_dir=str(best_dir) if has[best_dir] else None,
            best=best,
            references=references,
            no_update=None if self.updates else self._why_no_update(env_steps),
            eval_command=None if evaluated is None else f"tether eval --checkpoint {evaluated}",
            view_commands=(f"tether view {self.run_dir}", f"tether view {self.run_dir} --web")
            if saved
            else (),
        )

    def _why_no_update(self, env_steps: int) -> str:
        """The likely reason the learner never updated, from what the run counted."""
        if env_steps == 0:
            return (
                "no env step reached the replay: the run ended while its actors were starting "
                "(give it more --max-seconds)"
            )
        need = self.cfg.replay.min_size
        if any(self.replay.inserted.get(n, 0) < need for n in self.tasks):
            return (
                f"the replay held {env_steps} env steps, fewer than replay.min_size={need}: "
                "train longer, or lower replay.min_size"
            )
        return "the replay held enough rows, but no batch was sampled before the run stopped"
