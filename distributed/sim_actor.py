"""A sim actor process: the plain-Python acting loop, fed by replay inserts and weight pulls over Ray."""

from __future__ import annotations

import secrets
import threading
import time
from collections import deque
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
from learner.batch import PolicyWeights, TransitionBatch

INSERT_RETRY_S = 0.2


class SimActor:
    """Runs :class:`ActingLoop` on one batched env; never blocks stepping on a remote call.

    Inserts go to this actor's replay shard with at most ``max_inflight_inserts`` pending, each with an
    idempotency key ``actor_id:epoch:seq`` (epoch: this process); an insert the shard did not answer (it
    died and restarts, or timed out) is sent again with the same key, so the shard stores it exactly once
    and nothing is lost. An insert the shard refused (bad data) ends :meth:`run` with that error. New
    weights are requested asynchronously and installed when they have arrived.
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
        self._stop = threading.Event()
        self._failed = False
        self._inflight: deque[tuple[Any, str, TransitionBatch]] = deque()
        self._epoch, self._seq = secrets.token_hex(4), 0
        self.resent = 0
        self.weight_poll_failures = 0
        self.loop.reset(seed=seed)
        self._weights_request: Any = None
        self._weights_fetch: Any = None
        self._next_poll = 0.0

    def run(self, max_seconds: float | None = None) -> int:
        """Act until :meth:`stop` (or ``max_seconds``); returns env steps taken so far."""
        self._stop.clear()
        if self._failed:  # the last run died inside env code: end its episodes, keep what they flew
            self._failed = False
            for batch in self.loop.reset():
                self._insert(batch)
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

    def _insert(self, batch: TransitionBatch) -> None:
        while len(self._inflight) >= self.task.actors.max_inflight_inserts and not self._stop.is_set():
            self._settle_oldest()
        self._seq += 1
        key = f"{self.actor_id}:{self._epoch}:{self._seq}"
        self._inflight.append((self.shard.insert.remote(self.name, batch, key=key), key, batch))

    def _settle_oldest(self) -> None:
        """Wait for the oldest insert; send it again if the shard did not answer (dead, restarting or
        slow: the key makes a second copy a no-op); back off while inserts are ahead of the learner."""
        ref, key, batch = self._inflight.popleft()
        try:
            ahead = ray.get(ref, timeout=30.0)
        except ray.exceptions.RayTaskError:
            raise  # the shard ran the insert and refused it (bad data): surface it, do not hide it
        except (ray.exceptions.RayError, ray.exceptions.GetTimeoutError):
            self.resent += 1
            self._stop.wait(INSERT_RETRY_S)
            self._inflight.appendleft((self.shard.insert.remote(self.name, batch, key=key), key, batch))
            return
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
        """Ask the weight store for newer weights without blocking the acting; a store that died or
        restarted (its answer, or the weights it pointed to, lost) costs this poll only: ask again later."""
        try:
            if self._weights_fetch is not None:
                ready, _ = ray.wait([self._weights_fetch], timeout=0)
                if ready:
                    self._weights_fetch = None
                    weights: PolicyWeights = ray.get(ready[0])
                    self.loop.policy.load(weights)
                return
            if self._weights_request is None:
                self._weights_request = self.store.get_if_newer.remote(self.name, self.loop.policy.version)
                return
            ready, _ = ray.wait([self._weights_request], timeout=0)
            if ready:
                self._weights_request = None
                answer = ray.get(ready[0])
                if answer is not None:
                    self._weights_fetch = answer[1][0]
        except ray.exceptions.RayError:
            self._weights_request = self._weights_fetch = None
            self.weight_poll_failures += 1

    def stop(self) -> None:
        """Ask :meth:`run` to return (and push what was logged to the recording)."""
        self._stop.set()
        if self.rerun is not None:
            self.rerun.flush()


RemoteSimActor = ray.remote(SimActor)
