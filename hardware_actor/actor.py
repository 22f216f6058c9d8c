"""HardwareActor: fly episodes on the rig with a local policy; spool every transition before sending it.

Plain Python (the Ray wrapping lives in ``distributed/``): the sink and the weight source are injected
callables. Nothing remote runs on the control thread: batches go to disk and a sender thread delivers
them; weights are fetched between episodes in a worker thread with a timeout. A learner that does not
answer (the weight source raised or timed out) does not cut the episode in flight, but no new episode
starts until it answers again: the rig holds idle meanwhile (the e-stop still stops it).
"""

from __future__ import annotations

import concurrent.futures as cf
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from actors.chunker import TransitionChunker
from actors.noise import ActionNoise
from actors.policy import LocalPolicy
from actors.rollout import BatchOfOne, Rollout
from hardware_actor.rig_env import RigEnv, RigStopped
from hardware_actor.spool import SpoolSender, TransitionSpool
from learner.batch import PolicyWeights, Source, TransitionBatch

log = logging.getLogger(__name__)
GetIfNewer = Callable[[int], PolicyWeights | None]
Act = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""Chooses the action in [-1, 1]^4 from the normalised and the raw observation (policy, script, pilot)."""


class StepLogger(Protocol):
    """Where every real step is logged (``actors.rerun_log.rig_scene.rig_logger``); must never raise."""

    def log_single(self, *step: Any) -> None:
        """Log (obs, action, reward, terminated, truncated, info, version) of one step."""

    def close(self) -> Any:
        """Flush and close."""


@dataclass(frozen=True)
class EpisodeReport:
    """What one real episode did."""

    steps: int
    reward: float
    terminated: bool
    safety: str | None
    max_overrun_s: float
    policy_version: int
    ended_at: float = 0.0  # wall clock (time.time()) when its last step ended

    def line(self, n: int) -> str:
        """One printable line for episode ``n``."""
        return f"episode {n}: {self.steps} steps, return {self.reward:.2f}, safety {self.safety}"


def fly_episode(
    env: RigEnv, act: Act, chunker: TransitionChunker, store: Callable[[list[TransitionBatch]], None],
    version: int, logger: StepLogger | None = None,
) -> EpisodeReport:  # fmt: skip
    """Fly one episode of ``env`` with ``act`` (the shared :class:`~actors.rollout.Rollout` on the rig as a
    batch of one; the rig takes the normalised action); every batch the chunker completes goes to
    ``store``; every step goes to ``logger`` (which never raises) after the transition is stored."""
    rollout = Rollout(BatchOfOne(env), lambda obs, info: np.asarray(act(obs[0], info["obs_raw"]))[None], None)
    rollout.reset()
    steps, total, max_overrun = 0, 0.0, 0.0
    terminated = truncated = False
    while not (terminated or truncated):
        s = rollout.step()
        store(chunker.add(s.obs, s.action, s.reward, s.next_obs, s.terminated, s.truncated, version))
        reward, terminated, truncated = float(s.reward[0]), bool(s.terminated[0]), bool(s.truncated[0])
        if logger is not None:
            logger.log_single(s.obs[0], s.action[0], reward, terminated, truncated, s.info, version)
        steps, total = steps + 1, total + reward
        max_overrun = max(max_overrun, s.info["overrun_s"])
    ended_at = time.time()
    store(chunker.flush())
    return EpisodeReport(steps, total, terminated, s.info.get("safety"), max_overrun, version, ended_at)


def fly_to_spool(
    env: RigEnv, act: Act, spool: TransitionSpool, episodes: int, *, source: Source, gamma: float = 0.99,
    n_step: int = 1, chunk_size: int = 32, on_episode: Callable[[EpisodeReport], None] | None = None,
) -> list[EpisodeReport]:  # fmt: skip
    """Fly ``episodes`` episodes with ``act`` and append every transition to ``spool`` as ``source``
    (flown data is never thrown away); ``on_episode`` gets each report as its episode ends.

    An e-stop while waiting for the next episode ends the flight early (what was flown is kept)."""
    obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
    chunker = TransitionChunker(
        1, obs_dim, act_dim, gamma=gamma, n_step=n_step, chunk_size=chunk_size, source=source,
        actor_id=spool.actor_id,
    )  # fmt: skip

    def store(batches: list[TransitionBatch]) -> None:
        for batch in batches:
            spool.append(batch)

    reports = []
    for _ in range(episodes):
        try:
            reports.append(fly_episode(env, act, chunker, store, version=0))
        except RigStopped:
            break
        if on_episode is not None:
            on_episode(reports[-1])
    return reports


class HardwareActor:
    """Runs :class:`RigEnv` episodes; ``weights_timeout_s`` bounds the between-episode weight refresh.
    ``logger`` (optional, closed by :meth:`close`) gets every step."""

    def __init__(
        self,
        env: RigEnv,
        policy: LocalPolicy,
        noise: ActionNoise,
        chunker: TransitionChunker,
        spool: TransitionSpool,
        sender: SpoolSender,
        get_if_newer: GetIfNewer,
        *,
        weights_timeout_s: float = 2.0,
        logger: StepLogger | None = None,
    ) -> None:
        self.env, self.policy, self.noise, self.chunker = env, policy, noise, chunker
        self.spool, self.sender, self.get_if_newer = spool, sender, get_if_newer
        self.weights_timeout_s, self.logger = weights_timeout_s, logger
        self._pool = cf.ThreadPoolExecutor(1, thread_name_prefix="weights")
        self._fetch: cf.Future[PolicyWeights | None] | None = None
        self.learner_reachable = True

    def run_episode(self) -> EpisodeReport:
        """Fly one episode (operator-gated reset included), spool its transitions, then refresh weights.
        While the learner is unreachable it first holds idle, asking again every period."""
        if not self.learner_reachable:
            log.warning("the learner does not answer: holding idle until it does")
        while not self.learner_reachable:
            self.env.hold_idle()
            self.refresh_weights()
        report = fly_episode(self.env, self._act, self.chunker, self._spool, self.policy.version, self.logger)
        self.noise.reset(np.ones(1, bool))
        self.refresh_weights()
        return report

    def refresh_weights(self) -> bool:
        """Load newer weights if the source answers within the timeout; a slow source is left running
        and asked again next time. ``learner_reachable`` says whether it answered. Returns True if new
        weights were loaded."""
        if self._fetch is None:
            self._fetch = self._pool.submit(self.get_if_newer, self.policy.version)
        try:
            weights = self._fetch.result(timeout=self.weights_timeout_s)
        except cf.TimeoutError:
            self._unreachable(f"no answer in {self.weights_timeout_s:.1f} s")
            return False
        except Exception as exc:  # the learner is gone: no new episode until it is back
            self._fetch = None
            self._unreachable(f"{type(exc).__name__}: {exc}")
            return False
        self._fetch = None
        if not self.learner_reachable:
            log.warning("the learner answers again (flying v%d)", self.policy.version)
        self.learner_reachable = True
        if weights is None:
            return False
        try:
            self.policy.load(weights)
        except FloatingPointError as exc:
            log.error("refused weights: %s", exc)
            return False
        return True

    def _unreachable(self, why: str) -> None:
        if self.learner_reachable:
            log.warning("weight refresh failed (%s); v%d kept", why, self.policy.version)
        self.learner_reachable = False

    def close(self) -> None:
        """Idle the rig, stop the background threads (unsent batches stay in the spool), close the logger."""
        self.env.close()
        self.sender.close()
        if self.logger is not None:
            self.logger.close()
        self._pool.shutdown(wait=False, cancel_futures=True)

    def _act(self, obs: np.ndarray, obs_raw: np.ndarray) -> np.ndarray:
        return self.policy.act(obs[None])[0] + self.noise.sample()[0]

    def _spool(self, chunks: list[TransitionBatch]) -> None:
        for chunk in chunks:
            self.spool.append(chunk)
        if chunks:
            self.sender.notify()
