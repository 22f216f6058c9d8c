"""Load a run checkpoint's policy and evaluate it without Ray."""

from __future__ import annotations

from pathlib import Path

from actors.evaluate import EvalResult, evaluate
from distributed.checkpoints import load_policy


def evaluate_checkpoint(
    checkpoint: Path, *, episodes: int, seed: int, task: str | None = None
) -> tuple[EvalResult, str]:
    """Outcomes of ``episodes`` noise-free episodes and the env id."""
    policy, cfg, name = load_policy(checkpoint, task)
    tc = next(t for t in cfg.all_tasks() if t.task_name == name)
    return evaluate(tc.env.id, policy, episodes=episodes, seed=seed, env_kwargs=tc.env.kwargs), tc.env.id
