"""``tether train --local``: the run of :class:`distributed.run.Trainer` in one process, without Ray.

The same learner loop, replay shards (:class:`ReplayShard`, sampled by the same :class:`ReplayClient`),
chunker, acting loop (:class:`SimActor`), checkpoints and ``metrics.jsonl``; only the wiring differs: the
shards and the :class:`WeightStore` are plain objects, and the actors step whenever the learner has
nothing to learn (the rate limiter or ``learner.updates_per_env_step`` paces one against the other)::

    while not done:
        learned = learner.update(replay.next_batch(...))   # as far as the rate limit allows
        if not learned:
            every actor: one step of its envs -> inserts
"""

from __future__ import annotations

from pathlib import Path

import torch

from actors.evaluate import EvalResult
from distributed.actor_ports import LocalShardSink, LocalWeightSource
from distributed.config import ExperimentConfig
from distributed.evaluation import EVAL_SEED_OFFSET, evaluate_weights
from distributed.replay_client import ReplayClient
from distributed.rig_actor import RigHandle
from distributed.run_loop import RunLoop
from distributed.shard import ReplayShard
from distributed.sim_actor import SimActor
from distributed.task_state import TaskState
from distributed.weights import WeightStore, publish_local
from learner.batch import PolicyWeights


def unsupported(cfg: ExperimentConfig) -> list[str]:
    """The features of ``cfg`` an in-process run does not have (empty: it can run)."""
    out = []
    if cfg.rig is not None:
        out.append("rig (the hardware actor needs Ray)")
    if cfg.learner.split:
        out.append("learner.split (the policy learner is a Ray actor)")
    if cfg.cluster.address is not None:
        out.append("cluster.address (one process joins no cluster)")
    for tc in cfg.all_tasks():
        if tc.eval_scenarios is not None:
            out.append(f"eval_scenarios of task {tc.task_name}")
    if cfg.replay.samples_per_insert is None and cfg.learner.updates_per_env_step is None:
        out.append("no rate limit (set replay.samples_per_insert or learner.updates_per_env_step)")
    if not any(tc.actors.num_actors for tc in cfg.all_tasks()):
        out.append("actors.num_actors = 0 (nothing would act)")
    return out


class LocalTrainer(RunLoop):
    """A :class:`RunLoop` whose replay, weight store and actors live in this process. Its actors have no
    Ray task to restart: an actor's failure ends the run, with its checkpoint."""

    REFRESH_S = 0.0  # counts are a function call away: read them every loop

    def __init__(
        self, cfg: ExperimentConfig, run_dir: Path, *, resume: bool = False, init_from: Path | None = None
    ) -> None:
        missing = unsupported(cfg)
        if missing:
            raise ValueError(f"--local does not support: {'; '.join(missing)}")
        super().__init__(cfg, run_dir, resume=resume, init_from=init_from)

    def _wire(self) -> None:
        rc, run = self.cfg.replay, self.cfg.run
        specs = {n: t.spec.table() for n, t in self.tasks.items()}
        self.local_shards = [
            ReplayShard(specs, rc, shard=k, persist_dir=self.run_dir / "replay" / f"shard-{k}", seed=run.seed)
            for k in range(rc.shards)
        ]
        self.local_store: WeightStore[PolicyWeights] = WeightStore()
        prefetch = self.cfg.learner.prefetch_batches
        self.replay = ReplayClient.in_process(self.local_shards, rc, seed=run.seed, prefetch=prefetch)

    def _launch_rig(self) -> RigHandle | None:
        return None

    def _start_actors(self, task: TaskState) -> None:
        for i in range(task.cfg.actors.num_actors):
            shard = self.local_shards[i % len(self.local_shards)]
            actor = SimActor(
                task.cfg,
                f"{task.name}-sim-{i}",
                LocalShardSink(shard, task.name),
                LocalWeightSource(self.local_store, task.name),
                self._actor_seed(task, i),
                self.rerun_cfg,
            )
            task.actors.append(actor)
        self._learner_threads()

    def _supervise(self, task: TaskState) -> None:
        """Nothing to restart: an actor that fails raises in :meth:`_idle` and ends the run."""

    def _insert_demos(self, task: TaskState) -> None:
        for key, batch in task.demos:
            self.local_shards[0].insert(task.name, batch, key)

    def _put_weights(self, task: str, weights: PolicyWeights) -> None:
        publish_local(self.local_store, task, weights)

    def _launch_eval(self, task: TaskState) -> EvalResult:
        """Evaluate now; the loop reads the result on its next pass, as it reads a finished Ray task."""
        run = self.cfg.run
        weights = task.learner.policy_weights()
        result = evaluate_weights(task.cfg, weights, run.eval_episodes, run.seed + EVAL_SEED_OFFSET)
        self._learner_threads()
        return result

    def _eval_outcome(self, task: TaskState) -> EvalResult | None:
        result: EvalResult = task.eval_ref
        return result

    def _sync_replay(self, wait: bool) -> None:
        for shard in self.local_shards:
            shard.sync()

    def _stop_actors(self) -> None:
        for actor in self._actors():
            actor.stop()

    def _idle(self) -> None:
        """One step of every actor; an actor's failure ends the run (its checkpoint is written)."""
        for actor in self._actors():
            actor.step()

    def _learner_threads(self) -> None:
        """The learner's torch threads again: a SimActor and an evaluation set 1 for their process."""
        torch.set_num_threads(self.cfg.learner.threads(0))  # the actors step in this thread, in turn

    def _actors(self) -> list[SimActor]:
        return [a for t in self.tasks.values() for a in t.actors]
