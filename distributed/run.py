"""A training run over Ray: the replay shards, the weight store, the sim actors (supervised: restarted when
their loop fails) and the evaluations are Ray actors and tasks; the learner loop (:class:`RunLoop`) runs in
the driver process (``tether train``)."""

from __future__ import annotations

import logging
import math
import time
import uuid
from typing import Any

import ray
from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

from actors.evaluate import EvalResult
from distributed.actor_ports import RayShardSink, RayWeightSource
from distributed.cluster import start_ray
from distributed.evaluation import EVAL_SEED_OFFSET, evaluate_remote
from distributed.named_actor import NamedActor
from distributed.remote_health import REMOTE_ERRORS
from distributed.replay_client import ReplayClient
from distributed.rig_actor import RigHandle
from distributed.rig_config import local_resources
from distributed.run_loop import RunLoop
from distributed.shard import ReplayShard
from distributed.sim_actor import RemoteSimActor
from distributed.split_learner import SplitPolicySteps
from distributed.task_state import TaskState
from distributed.weights import WeightStore, publish
from learner.batch import PolicyWeights

log = logging.getLogger(__name__)
RemoteShard = ray.remote(ReplayShard)
RemoteWeightStore = ray.remote(WeightStore)
RESTART_WINDOW_S = 15.0  # calls bouncing off one restarting actor process within this count once


class Trainer(RunLoop):
    """A :class:`RunLoop` whose replay, weight store, actors and evaluations are Ray actors and tasks."""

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
        if self.cfg.learner.split:  # the actor steps in a process of their own, one per task
            threads = self.cfg.learner.threads(self.cfg.sim_actor_count())
            for task in self.tasks.values():
                every = self.cfg.learner.exchange_every
                task.policy_steps = SplitPolicySteps(task.learner, every, threads, run.call_timeout_s)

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
