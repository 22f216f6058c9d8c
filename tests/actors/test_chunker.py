"""n-step folding of per-step results into transition chunks."""

from __future__ import annotations

import numpy as np
import pytest

from actors.chunker import TransitionChunker


def _chunker(n: int, num_envs: int = 2, chunk: int = 1) -> TransitionChunker:
    return TransitionChunker(
        num_envs, 1, 1, gamma=0.5, n_step=n, chunk_size=chunk, source="sim", actor_id="a"
    )


def _step(c: TransitionChunker, t: int, term=(False, False), trunc=(False, False)):
    obs = np.array([[t], [100 + t]], np.float32)
    return c.add(
        obs, np.zeros((2, 1)), np.array([1.0, 2.0]) * (t + 1), obs + 1, np.array(term), np.array(trunc), 7
    )


def test_one_step_emits_every_step_with_gamma_discount():
    c = _chunker(1)
    (b,) = _step(c, 0)
    assert b.reward.tolist() == [1.0, 2.0]
    assert b.discount.tolist() == [0.5, 0.5]
    assert b.next_obs[:, 0].tolist() == [1.0, 101.0]
    assert b.policy_version.tolist() == [7, 7]


def test_three_step_return_is_discounted_sum():
    c = _chunker(3)
    assert _step(c, 0) == [] and _step(c, 1) == []
    (b,) = _step(c, 2)
    # env 0 rewards 1, 2, 3 -> 1 + 0.5*2 + 0.25*3 ; next_obs = s_3 = 2 + 1
    assert b.reward.tolist() == pytest.approx([2.75, 5.5])
    assert b.obs[:, 0].tolist() == [0.0, 100.0]
    assert b.next_obs[:, 0].tolist() == [3.0, 103.0]
    assert b.discount.tolist() == [0.125, 0.125]


def test_episode_end_flushes_short_windows_and_keeps_flags():
    c = _chunker(3)
    _step(c, 0)
    (b,) = _step(c, 1, term=(True, False), trunc=(False, True))
    # both envs ended after 2 steps: windows of length 2 (from t=0) and 1 (from t=1), for each env
    assert len(b) == 4
    assert sorted(b.discount.tolist()) == [0.25, 0.25, 0.5, 0.5]
    assert b.terminated.sum() == 2 and b.truncated.sum() == 2
    env0 = b.obs[:, 0] < 50
    assert sorted(b.reward[env0].tolist()) == pytest.approx([2.0, 2.0])  # 1 + 0.5*2 and 2
    # after the reset nothing is pending: the next windows start fresh
    assert _step(c, 2) == []


def test_no_step_is_lost_over_many_episodes():
    rng = np.random.default_rng(0)
    c = _chunker(4, num_envs=2, chunk=5)
    rows = 0
    for t in range(200):
        term = tuple(rng.random(2) < 0.1)
        rows += sum(len(b) for b in _step(c, t, term=term))
    rows += sum(len(b) for b in c.flush())
    pending_windows = int(c.count.sum())  # steps whose n-step window is still open
    assert rows + pending_windows == 400


def test_cutting_the_episodes_emits_the_open_windows_as_truncated_and_none_spans_the_reset():
    """The issue's reproduction: after an env failure the env is reset under the chunker; before, the next
    3-step window ran from obs 100 of the old episode to next_obs 1 of the new one."""
    c = _chunker(3)
    for t in range(5):
        _step(c, t)  # 3 full windows emitted per env, 2 steps (t=3, 4) still open
    (b,) = c.cut_episodes()
    assert len(b) == 4 and b.truncated.all() and not b.terminated.any()  # windows from t=3 and t=4
    env0 = b.obs[:, 0] < 50
    assert sorted(b.obs[env0, 0].tolist()) == [3.0, 4.0] and set(b.next_obs[env0, 0].tolist()) == {5.0}
    assert sorted(b.discount[env0].tolist()) == [0.25, 0.5]
    assert b.reward[env0].tolist() == pytest.approx([4.0 + 0.5 * 5.0, 5.0])  # rewards of t=3, 4
    after = []
    for t in range(50, 55):  # a fresh episode: obs 50.. (and 150..)
        after += _step(c, t)
    obs, nxt = np.concatenate([x.obs[:, 0] for x in after]), np.concatenate([x.next_obs[:, 0] for x in after])
    assert obs.min() >= 50 and np.all(nxt - obs == 3)  # every window lies inside the new episode
    assert c.cut_episodes() != [] and c.cut_episodes() == []  # nothing twice


def test_the_acting_loops_reset_hands_back_what_the_cut_episodes_held():
    import gymnasium as gym

    from actors.loop import ActingLoop
    from actors.noise import ActionNoise, NoiseConfig
    from actors.policy import LocalPolicy

    env = gym.make_vec("Pendulum-v1", num_envs=2, vectorization_mode="sync")
    chunker = TransitionChunker(2, 3, 1, gamma=0.9, n_step=3, chunk_size=1, source="sim", actor_id="a")
    rng = np.random.default_rng(0)
    loop = ActingLoop(env, LocalPolicy(3, 1, (8,)), ActionNoise(NoiseConfig(), 2, 1, rng), chunker,
                      warmup_steps=0, rng=rng)  # fmt: skip
    loop.reset(seed=0)
    emitted = [b for _ in range(4) for b in loop.step()]
    pending = loop.reset(seed=1)
    rows = sum(len(b) for b in emitted + pending)
    assert rows == 8 and all(b.truncated.all() for b in pending)  # every step, each in exactly one row
    assert sum(len(b) for b in pending) == 4  # the two open windows per env (steps 3 and 4)
    env.close()


FIELDS = ("obs", "action", "reward", "next_obs", "terminated", "truncated", "discount", "policy_version")
DTYPES = (np.float32, np.float32, np.float32, np.float32, np.bool_, np.bool_, np.float32, np.int64)


class _Reference:
    """The n-step windows written out per env with lists: the chunker's contract, one row at a time."""

    def __init__(self, num_envs: int, gamma: float, n: int) -> None:
        self.gamma, self.n = gamma, n
        self.open: list[list[tuple]] = [[] for _ in range(num_envs)]  # (obs, action, reward, version)
        self.last_next: list = [None] * num_envs

    def _window(self, e: int, k: int, next_obs, terminated: bool, truncated: bool) -> tuple:
        steps = self.open[e][k:]
        obs, act, _, ver = steps[0]
        ret = sum(self.gamma**j * r for j, (_, _, r, _) in enumerate(steps))
        return obs, act, ret, next_obs, terminated, truncated, self.gamma ** len(steps), ver

    def add(self, obs, act, rew, next_obs, term, trunc, ver) -> list[tuple]:
        rows = []
        for e in range(len(self.open)):
            self.open[e].append((obs[e], act[e], rew[e], ver[e]))
            self.last_next[e] = next_obs[e]
            if len(self.open[e]) == self.n:
                rows.append(self._window(e, 0, next_obs[e], term[e], trunc[e]))
                self.open[e].pop(0)
            if term[e] or trunc[e]:
                rows += [self._window(e, k, next_obs[e], term[e], trunc[e]) for k in range(len(self.open[e]))]
                self.open[e] = []
        return rows

    def cut(self) -> list[tuple]:
        rows = [
            self._window(e, k, self.last_next[e], False, True)
            for e, o in enumerate(self.open)
            for k in range(len(o))
        ]
        self.open = [[] for _ in self.open]
        return rows


def _key(row: tuple) -> float:
    return float(row[0][0])


def _assert_same_rows(batches: list, expected: list[tuple]) -> None:
    """``batches`` hold exactly ``expected``, in any order (the first obs entry names the env and step)."""
    got = sorted((tuple(getattr(b, k)[i] for k in FIELDS) for b in batches for i in range(len(b))), key=_key)
    want = sorted(expected, key=_key)
    assert len(got) == len(want)
    for g, w in zip(got, want, strict=True):
        for k, gv, wv in zip(FIELDS, g, w, strict=True):
            np.testing.assert_allclose(gv, wv, rtol=1e-6, atol=1e-6, err_msg=k)


@pytest.mark.parametrize("reward_dim", [0, 2])
def test_random_episodes_match_the_per_env_reference(reward_dim: int):
    """Three envs, random terminations and truncations, per-env versions, a cut and a flush: each batch
    holds exactly the windows the reference emitted since the last one, as soon as there are ``chunk``."""
    num_envs, n, gamma, chunk = 3, 3, 0.9, 4
    rng = np.random.default_rng(reward_dim)
    c = TransitionChunker(num_envs, 2, 2, gamma=gamma, n_step=n, chunk_size=chunk, source="real",
                          actor_id="r1", reward_dim=reward_dim)  # fmt: skip
    ref = _Reference(num_envs, gamma, n)
    expected: list[tuple] = []
    for t in range(61):
        obs = np.stack([[1000 * e + t, rng.normal()] for e in range(num_envs)])
        act = rng.uniform(-1, 1, (num_envs, 2))
        rew = rng.normal(size=(num_envs, reward_dim) if reward_dim else num_envs)
        nxt = obs + rng.normal(size=obs.shape)
        term, trunc = rng.random(num_envs) < 0.12, rng.random(num_envs) < 0.08
        ver = rng.integers(0, 100, num_envs)
        expected += ref.add(obs, act, rew, nxt, term, trunc, ver)
        batches = c.add(obs, act, rew, nxt, term, trunc, ver)
        if t in (30, 60):  # an env error (a cut) mid-way, the end of the run (a flush) at the end
            expected += ref.cut() if t == 30 else []
            batches += c.cut_episodes() if t == 30 else c.flush()
        elif len(expected) < chunk:  # a batch waits for chunk rows
            assert batches == []
            continue
        assert len(batches) <= 2 and all((b.source, b.actor_id) == ("real", "r1") for b in batches)
        for b in batches:
            assert tuple(getattr(b, k).dtype for k in FIELDS) == tuple(map(np.dtype, DTYPES))
            b.validate(2, 2, reward_dim)
        _assert_same_rows(batches, expected)
        expected = []
    assert c.flush() == [] and expected == []
