"""Turn per-step results of ``N`` parallel envs into n-step :class:`TransitionBatch` chunks (vectorised)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from learner.batch import Source, TransitionBatch


class TransitionChunker:
    """Folds rewards into ``n``-step returns per env and hands out batches of at least ``chunk_size``.

    For a window of ``m <= n`` steps starting at ``t``: ``reward = sum_j gamma^j r_{t+j}``,
    ``next_obs = s_{t+m}``, ``discount = gamma^m``, ``terminated``/``truncated`` from step ``t+m-1``.
    Windows shorter than ``n`` are emitted when an episode ends, so no step is ever lost. With
    ``reward_dim = k`` the reward is a vector per step (one per objective), folded the same way.
    """

    def __init__(
        self,
        num_envs: int,
        obs_dim: int,
        act_dim: int,
        *,
        gamma: float,
        n_step: int,
        chunk_size: int,
        source: Source,
        actor_id: str,
        reward_dim: int = 0,
    ) -> None:
        self.n, self.gamma, self.chunk_size = n_step, gamma, chunk_size
        self.source, self.actor_id = source, actor_id
        self.obs = np.zeros((n_step, num_envs, obs_dim), np.float32)
        self.act = np.zeros((n_step, num_envs, act_dim), np.float32)
        self.rew = np.zeros((n_step, num_envs, reward_dim) if reward_dim else (n_step, num_envs), np.float64)
        self.ver = np.zeros((n_step, num_envs), np.int64)
        self.count = np.zeros(num_envs, np.int64)
        self.last_next_obs = np.zeros((num_envs, obs_dim), np.float32)  # s' of each env's latest step
        self.t = -1
        self._pending: list[dict[str, NDArray[np.generic]]] = []
        self._pending_rows = 0

    def add(
        self,
        obs: NDArray[np.floating],
        action: NDArray[np.floating],
        reward: NDArray[np.floating],
        next_obs: NDArray[np.floating],
        terminated: NDArray[np.bool_],
        truncated: NDArray[np.bool_],
        policy_version: int | NDArray[np.int64],
    ) -> list[TransitionBatch]:
        """Record one step of every env; return the chunks that are now full (possibly none)."""
        self.t += 1
        s = self.t % self.n
        self.obs[s], self.act[s], self.rew[s], self.ver[s] = obs, action, reward, policy_version
        self.count = np.minimum(self.count + 1, self.n)
        self.last_next_obs[:] = next_obs
        done = terminated | truncated
        full = self.count == self.n
        self._emit(full, self.n, next_obs, terminated, truncated)
        self.count[full] -= 1
        for m in range(self.n - 1, 0, -1):  # episode ended: flush the shorter windows
            self._emit(done & (self.count >= m), m, next_obs, terminated, truncated)
        self.count[done] = 0
        return self._take(force=False)

    def cut_episodes(self) -> list[TransitionBatch]:
        """End every env's episode where it stands (the env is reset under it: an env error, a failed
        insert): the open windows are emitted as truncated ones ending at the last ``s'`` (they happened,
        and bootstrapping from there is right), so no window spans the reset and no step is lost. Returns
        every pending batch, as :meth:`flush` does."""
        truncated, terminated = np.ones(len(self.count), bool), np.zeros(len(self.count), bool)
        for m in range(self.n - 1, 0, -1):
            self._emit(self.count >= m, m, self.last_next_obs, terminated, truncated)
        self.count[:] = 0
        return self.flush()

    def flush(self) -> list[TransitionBatch]:
        """Return whatever complete windows are pending, regardless of ``chunk_size``."""
        return self._take(force=True)

    def _emit(
        self,
        rows: NDArray[np.bool_],
        m: int,
        next_obs: NDArray[np.floating],
        terminated: NDArray[np.bool_],
        truncated: NDArray[np.bool_],
    ) -> None:
        if not rows.any():
            return
        start = (self.t - m + 1) % self.n
        ret = np.zeros((int(rows.sum()), *self.rew.shape[2:]))
        for j in range(m):
            ret += self.gamma**j * self.rew[(start + j) % self.n, rows]
        self._pending.append(
            {
                "obs": self.obs[start, rows].copy(),
                "action": self.act[start, rows].copy(),
                "reward": ret.astype(np.float32),
                "next_obs": np.asarray(next_obs[rows], np.float32),
                "terminated": np.asarray(terminated[rows], bool),
                "truncated": np.asarray(truncated[rows], bool),
                "discount": np.full(len(ret), self.gamma**m, np.float32),
                "policy_version": self.ver[start, rows].copy(),
            }
        )
        self._pending_rows += len(ret)

    def _take(self, *, force: bool) -> list[TransitionBatch]:
        if self._pending_rows == 0 or (not force and self._pending_rows < self.chunk_size):
            return []
        arrays = {k: np.concatenate([p[k] for p in self._pending]) for k in self._pending[0]}
        self._pending, self._pending_rows = [], 0
        return [TransitionBatch(source=self.source, actor_id=self.actor_id, **arrays)]
