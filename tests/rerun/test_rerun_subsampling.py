"""Which envs, episodes and steps are logged follows the config exactly (counted at the painter)."""

from __future__ import annotations

import numpy as np
import rerun as rr

from actors.rerun_log.config import RerunConfig
from actors.rerun_log.logger import RolloutLogger
from actors.rerun_log.painter import ScenePainter, StepView
from actors.rerun_log.viewer import cli_overrides

EPISODE = 5  # every env's episodes end every 5 steps


class Counting(ScenePainter):
    def __init__(self) -> None:
        self.steps: list[tuple[int, int]] = []  # (logger step, env)
        self.episodes: list[int] = []

    def episode(self, rec: rr.RecordingStream, path: str, k: int) -> None:
        self.episodes.append(k)

    def step(self, rec: rr.RecordingStream, path: str, k: int, view: StepView) -> None:
        self.steps.append((self.now, k))


def drive(cfg: RerunConfig, num_envs: int, steps: int, log_all: bool = False) -> Counting:
    painter = Counting()
    logger = RolloutLogger(
        cfg, "a", painter, num_envs, rr.RecordingStream("t", recording_id="r"), log_all=log_all
    )
    logger.rec.memory_recording()  # a real sink, in memory
    for t in range(steps):
        painter.now = t
        done = np.full(num_envs, (t + 1) % EPISODE == 0)
        logger(np.zeros((num_envs, 1)), np.zeros((num_envs, 1)), np.zeros(num_envs), done, done, {}, 0)
    assert logger.errors == 0
    return painter


def test_env_indices_every_k_episodes_and_every_n_steps() -> None:
    cfg = RerunConfig(env_indices=(1, 3, 9), every_k_episodes=3, every_n_steps=2)
    painter = drive(cfg, num_envs=4, steps=35)  # 7 episodes: 0, 3, 6 are logged
    logged_steps = [t for t in range(35) if ((t // EPISODE) % 3 == 0 and (t % EPISODE) % 2 == 0) or
                    ((t // EPISODE) % 3 == 0 and t % EPISODE == EPISODE - 1)]  # fmt: skip
    assert painter.steps == [(t, k) for t in logged_steps for k in (1, 3)]
    assert painter.episodes == [1, 3] * 3


def test_log_all_logs_every_env_every_step() -> None:
    painter = drive(RerunConfig(every_k_episodes=10, every_n_steps=4), num_envs=3, steps=12, log_all=True)
    assert painter.steps == [(t, k) for t in range(12) for k in range(3)]


def test_cli_modes() -> None:
    assert cli_overrides(["save"]) == ["rerun.mode=save"]
    assert cli_overrides(["connect", "laptop:9876"]) == cli_overrides(["connect=laptop:9876"])
    assert cli_overrides(["serve=0.0.0.0"]) == ["rerun.mode=serve", "rerun.address=0.0.0.0"]
    for bad in (["connect"], ["off", "x:1"], ["record"]):
        try:
            cli_overrides(bad)
        except ValueError:
            continue
        raise AssertionError(f"{bad} accepted")
