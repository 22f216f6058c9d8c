"""A sim actor process: the plain-Python acting loop, fed by replay inserts and weight pulls over Ray."""

from __future__ import annotations

import threading
import time
from typing import Any

import numpy as np
import ray
import torch

from actors.chunker import TransitionChunker
from actors.loop import ActingLoop
from actors.noise import ActionNoise
from actors.policy import LocalPolicy
from actors.rerun_log.config import RerunConfig
from actors.rerun_log.logger import RolloutLogger
from distributed.config import TaskConfig
from distributed.env_spec import spec_of
from envs.factory import make_vector_env
from learner.batch import PolicyWeights


class SimActor:
    """Runs :class:`ActingLoop` on one batched env; never blocks stepping on a remote call.

    Inserts go to this actor's replay shard fire-and-forget with at most ``max_inflight_inserts`` pending;
    new weights are requested asynchronously and installed when they have arrived.
    """

    def __init__(
        self,
        task: TaskConfig,
        actor_id: str,
        shard: Any,
        store: Any,
        seed: int,
        rerun: RerunConfig | None = None,
    ) -> None:
        torch.set_num_threads(1)
        self.task, self.actor_id, self.shard, self.store = task, actor_id, shard, store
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
        self.loop.reset(seed=seed)
        self._stop = threading.Event()
        self._failed = False
        self._inflight: list[Any] = []
        self._weights_request: Any = None
        self._weights_fetch: Any = None
        self._next_poll = 0.0

    def run(self, max_seconds: float | None = None) -> int:
        """Act until :meth:`stop` (or ``max_seconds``); returns env steps taken so far."""
        self._stop.clear()
        if self._failed:  # the last run died inside env code: its episodes cannot be trusted
            self.loop.reset()
            self._failed = False
        deadline = None if max_seconds is None else time.monotonic() + max_seconds
        try:
            while not self._stop.is_set() and (deadline is None or time.monotonic() < deadline):
                for batch in self.loop.step():
                    self._insert(batch)
                if time.monotonic() >= self._next_poll:  # one round trip per interval, not per step
                    self._next_poll = time.monotonic() + self.task.actors.weight_poll_s
                    self._poll_weights()
        except Exception:
            self._failed = True
            raise
        return self.loop.env_steps

    def _insert(self, batch: Any) -> None:
        ahead = False
        while len(self._inflight) >= self.task.actors.max_inflight_inserts:
            done, self._inflight = ray.wait(self._inflight, num_returns=1, timeout=30.0)
            if not done:  # the shard is not answering: stop waiting for the oldest call, keep acting
                self._inflight = self._inflight[1:]
            else:
                ahead = ray.get(done[0])  # also surfaces insert errors (bad data) instead of hiding them
        self._inflight.append(self.shard.insert.remote(self.name, batch))
        if ahead:
            self._wait_for_learner()

    def _wait_for_learner(self, max_wait_s: float = 5.0) -> None:
        """Back-pressure: pause acting while replay says inserts are ahead of the learner's sampling."""
        deadline = time.monotonic() + max_wait_s
        delay = 0.002
        while not self._stop.is_set() and time.monotonic() < deadline:
            try:
                if not ray.get(self.shard.inserts_ahead.remote(self.name), timeout=max_wait_s):
                    return
            except ray.exceptions.RayError:
                return
            self._stop.wait(delay)
            delay = min(2 * delay, 0.05)

    def _poll_weights(self) -> None:
        if self._weights_fetch is not None:
            ready, _ = ray.wait([self._weights_fetch], timeout=0)
            if ready:
                weights: PolicyWeights = ray.get(ready[0])
                self.loop.policy.load(weights)
                self._weights_fetch = None
            return
        if self._weights_request is None:
            self._weights_request = self.store.get_if_newer.remote(self.name, self.loop.policy.version)
            return
        ready, _ = ray.wait([self._weights_request], timeout=0)
        if ready:
            answer = ray.get(ready[0])
            self._weights_request = None
            if answer is not None:
                self._weights_fetch = answer[1][0]

    def stop(self) -> None:
        """Ask :meth:`run` to return (and push what was logged to the recording)."""
        self._stop.set()
        if self.rerun is not None:
            self.rerun.flush()


RemoteSimActor = ray.remote(SimActor)
