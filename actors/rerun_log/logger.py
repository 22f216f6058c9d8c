"""``RolloutLogger``: one actor's rollouts into the run's recording, subsampled, never in the way.

The acting loop calls it once per step. It picks which envs and episodes are logged, sets the timelines
(``wall``, ``env_step``, ``weight_version``) and hands the envs to log to a scene painter. Every error of
the sink or a painter is caught and counted; after ``max_errors`` the logger turns itself off, so a
vanished viewer or a bad value never stops the actor.
"""

from __future__ import annotations

import logging
import time
from typing import Any

import numpy as np
import rerun as rr
from numpy.typing import NDArray

from actors.rerun_log.config import RerunConfig
from actors.rerun_log.painter import ScenePainter, StepView
from actors.rerun_log.scenes import painter_for
from actors.rerun_log.sink import open_stream
from envs.factory import BoxVectorEnv

log = logging.getLogger(__name__)


class RolloutLogger:
    """Logs envs of one actor's batch under ``actors/<actor_id>/env-<k>/``.

    Usage::

        logger = RolloutLogger.for_env(cfg.rerun, "mav-sim-0", env)
        # the rig: RolloutLogger.open(cfg.rerun, "rig", MavPainter(mav_cfg, goal), 1, log_all=True)
        loop = ActingLoop(..., logger=logger)
        ...
        logger.close()
    """

    def __init__(
        self,
        cfg: RerunConfig,
        actor_id: str,
        painter: ScenePainter,
        num_envs: int,
        rec: rr.RecordingStream | None,
        *,
        log_all: bool = False,
    ) -> None:
        self.cfg, self.actor_id, self.painter, self.rec = cfg, actor_id, painter, rec
        log_all = log_all or cfg.log_all
        self.envs = list(range(num_envs)) if log_all else sorted({k for k in cfg.env_indices if k < num_envs})
        self.every_k = 1 if log_all else cfg.every_k_episodes
        self.every_n = 1 if log_all else cfg.every_n_steps
        self.steps = 0
        self.logged_steps = 0
        self.errors = 0
        self.episodes = dict.fromkeys(self.envs, 0)
        self._episode_step = dict.fromkeys(self.envs, 0)
        self._return = dict.fromkeys(self.envs, 0.0)
        self._fresh = set(self.envs)
        self._set_up: set[int] = set()
        self._last_flush = time.monotonic()

    @classmethod
    def open(
        cls, cfg: RerunConfig, actor_id: str, painter: ScenePainter, num_envs: int, *, log_all: bool = False
    ) -> RolloutLogger:
        """A logger with its own stream into the recording of ``cfg`` (the hardware actor's entry point)."""
        rec = _guarded(lambda: open_stream(cfg, actor_id), actor_id)
        return cls(cfg, actor_id, painter, num_envs, rec, log_all=log_all)

    @classmethod
    def for_env(
        cls, cfg: RerunConfig, actor_id: str, env: BoxVectorEnv, *, log_all: bool = False
    ) -> RolloutLogger:
        """:meth:`open` with the painter of ``env``'s family (MAV, ship or generic)."""
        return cls.open(cfg, actor_id, painter_for(env, cfg.trail_points), env.num_envs, log_all=log_all)

    @property
    def enabled(self) -> bool:
        """Whether anything is still being logged."""
        return self.rec is not None

    def path(self, k: int) -> str:
        """Entity path of env ``k``."""
        return f"actors/{self.actor_id}/env-{k}"

    def logging(self, k: int) -> bool:
        """Whether env ``k``'s current episode is one of the logged ones."""
        return k in self.episodes and self.episodes[k] % self.every_k == 0

    def __call__(
        self,
        obs: NDArray[np.floating],
        action: NDArray[np.floating],
        reward: NDArray[np.floating],
        terminated: NDArray[np.bool_],
        truncated: NDArray[np.bool_],
        info: dict[str, Any],
        version: int,
    ) -> None:
        """Log one step of the batch (``obs`` is what the policy saw, ``action`` what the env got)."""
        self.steps += 1
        if self.rec is None:
            return
        done = np.asarray(terminated) | np.asarray(truncated)
        rows = [
            k for k in self.envs
            if self.logging(k) and (self._episode_step[k] % self.every_n == 0 or done[k])
        ]  # fmt: skip
        if rows:
            self._log(self.rec, rows, StepView(obs, action, reward, done, info), version)
        self._advance(done, reward)

    def log_single(
        self,
        obs: NDArray[np.floating],
        action: NDArray[np.floating],
        reward: float,
        terminated: bool,
        truncated: bool,
        info: dict[str, Any],
        version: int,
    ) -> None:
        """One step of a single (non-vector) env such as the rig's ``RigEnv``, as a batch of one."""
        batch_info = {key: np.asarray(value)[None] for key, value in info.items()}
        self(
            np.asarray(obs)[None], np.asarray(action)[None], np.array([reward]),
            np.array([terminated]), np.array([truncated]), batch_info, version,
        )  # fmt: skip

    def _log(self, rec: rr.RecordingStream, rows: list[int], view: StepView, version: int) -> None:
        try:
            rec.set_time("wall", timestamp=time.time())
            rec.set_time("env_step", sequence=self.steps)
            rec.set_time("weight_version", sequence=version)
            for k in rows:
                path = self.path(k)
                if k not in self._set_up:
                    self.painter.setup(rec, path, k)
                    rec.log(f"{path}/series/reward", rr.SeriesLines(names="reward"), static=True)
                    self._set_up.add(k)
                if k in self._fresh:
                    self.painter.episode(rec, path, k)
                    self._fresh.discard(k)
                self.painter.step(rec, path, k, view)
                rec.log(f"{path}/series/reward", rr.Scalars(float(view.reward[k])))
                if view.done[k]:
                    ret = self._return[k] + float(view.reward[k])
                    rec.log(f"{path}/episode_return", rr.Scalars(ret))
            self.logged_steps += 1
        except Exception as e:  # logging must never take the actor down
            self._error(e)

    def _advance(self, done: NDArray[np.bool_], reward: NDArray[np.floating]) -> None:
        """Episode bookkeeping of the logged envs; flush after a logged episode (rate-limited)."""
        ended_logged = False
        for k in self.envs:
            self._return[k] += float(reward[k])
            self._episode_step[k] += 1
            if done[k]:
                ended_logged |= self.logging(k)
                self.episodes[k] += 1
                self._episode_step[k], self._return[k] = 0, 0.0
                self._fresh.add(k)
        now = time.monotonic()
        if ended_logged and now - self._last_flush >= self.cfg.flush_every_s:
            self._last_flush = now
            self.flush(timeout_s=0.05)

    def flush(self, timeout_s: float = 1.0) -> None:
        """Push buffered data to the sink, waiting at most ``timeout_s``."""
        if self.rec is not None:
            try:
                self.rec.flush(timeout_sec=timeout_s)
            except Exception as e:
                self._error(e)

    def close(self) -> None:
        """Flush and close the sink (the .rrd file gets its footer); the logger is off afterwards."""
        if self.rec is None:
            return
        self.flush()
        rec, self.rec = self.rec, None
        _guarded(rec.disconnect, self.actor_id)

    def _error(self, e: Exception) -> None:
        self.errors += 1
        if self.errors == 1 or self.errors >= self.cfg.max_errors:
            log.warning("rerun logging of %s failed (%d errors): %r", self.actor_id, self.errors, e)
        if self.errors >= self.cfg.max_errors:
            log.warning("rerun logging of %s turned off", self.actor_id)
            self.rec = None


def _guarded(fn: Any, actor_id: str) -> Any:
    """``fn()``, or ``None`` (with a warning) if it raises: opening or closing a sink never fails an actor."""
    try:
        return fn()
    except Exception as e:
        log.warning("rerun sink of %s: %r; not logging", actor_id, e)
        return None
