"""A sim actor: the plain-Python acting loop, fed into a transition sink, taking weights from a source.

Over Ray (``RemoteSimActor``) its ports are :mod:`distributed.actor_ports`' Ray adapters; in one process
(``tether train --local``) the in-process ones, stepped by the driver through :meth:`SimActor.step`.
"""

from __future__ import annotations

import secrets
import threading
import time

import numpy as np
import ray
import torch

from actors.chunker import TransitionChunker
from actors.loop import ActingLoop
from actors.noise import ActionNoise
from actors.policy import LocalPolicy
from actors.ports import TransitionSink, WeightSource
from actors.rerun_log.config import RerunConfig
from actors.rerun_log.logger import RolloutLogger
from distributed.config import TaskConfig
from distributed.env_spec import spec_of
from envs.factory import make_vector_env
from learner.batch import TransitionBatch


class SimActor:
    """Runs :class:`ActingLoop` on one batched env; never blocks stepping on a remote call.

    Each batch goes to ``sink`` with an idempotency key ``actor_id:epoch:seq`` (epoch: this process), so
    a resend after a lost answer is stored once; a batch the sink refused (bad data) ends :meth:`run` with
    that error. New weights are polled from ``weights`` at most every ``actors.weight_poll_s``.
    """

    def __init__(
        self,
        task: TaskConfig,
        actor_id: str,
        sink: TransitionSink,
        weights: WeightSource,
        seed: int,
        rerun: RerunConfig | None = None,
    ) -> None:
        torch.set_num_threads(1)
        self.task, self.actor_id, self.sink, self.weights = task, actor_id, sink, weights
        self.name = task.task_name
        env = make_vector_env(task.env.id, task.actors.envs_per_actor, **task.env.kwargs)
        spec = spec_of(env, task)
        obs_dim, act_dim = spec.obs_dim, spec.act_dim
        self.rerun = None if rerun is None else RolloutLogger.for_env(rerun, actor_id, env)
        rng = np.random.default_rng(seed)
        self.loop = ActingLoop(
            env,
            LocalPolicy(obs_dim, act_dim, task.agent.actor_hidden),
            ActionNoise(task.actors.noise, env.num_envs, act_dim, rng),
            TransitionChunker(
                env.num_envs,
                obs_dim,
                act_dim,
                gamma=task.agent.gamma,
                n_step=task.agent.n_step,
                chunk_size=task.actors.chunk_size,
                source="sim",
                actor_id=actor_id,
                reward_dim=spec.reward_dim,
            ),
            warmup_steps=task.actors.warmup_steps,
            rng=rng,
            logger=self.rerun,
            reward_vector=spec.reward_weights is not None,
        )
        self._stop = threading.Event()
        self._failed = False
        self._epoch, self._seq = secrets.token_hex(4), 0
        self.loop.reset(seed=seed)
        self._next_poll = 0.0

    def run(self, max_seconds: float | None = None) -> int:
        """Act until :meth:`stop` (or ``max_seconds``); returns env steps taken so far."""
        self._stop.clear()
        self.sink.resume()
        if self._failed:  # the last run died inside env code: end its episodes, keep what they flew
            self._failed = False
            for batch in self.loop.reset():
                self._insert(batch)
        deadline = None if max_seconds is None else time.monotonic() + max_seconds
        try:
            while not self._stop.is_set() and (deadline is None or time.monotonic() < deadline):
                self.step()
        except Exception:
            self._failed = True
            raise
        return self.loop.env_steps

    def step(self) -> None:
        """One step of every env: full chunks go to the sink; newer weights are polled once an interval."""
        for batch in self.loop.step():
            self._insert(batch)
        if time.monotonic() >= self._next_poll:  # one round trip per interval, not per step
            self._next_poll = time.monotonic() + self.task.actors.weight_poll_s
            weights = self.weights.poll(self.loop.policy.version)
            if weights is not None:
                self.loop.policy.load(weights)

    def _insert(self, batch: TransitionBatch) -> None:
        self._seq += 1
        self.sink.insert(batch, key=f"{self.actor_id}:{self._epoch}:{self._seq}")

    def stop(self) -> None:
        """Ask :meth:`run` to return (and push what was logged to the recording)."""
        self._stop.set()
        self.sink.interrupt()
        if self.rerun is not None:
            self.rerun.flush()


RemoteSimActor = ray.remote(SimActor)
