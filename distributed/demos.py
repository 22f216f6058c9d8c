"""Demonstrations for a run: the ``source="demo"`` batches of the folders a task's ``demos`` names, checked
against the task's sizes before anything starts, each with an idempotency key so that a resumed run
(whose replay already holds them) does not store them twice."""

from __future__ import annotations

from pathlib import Path

from distributed.env_spec import EnvSpec
from hardware_actor.demo import load_demos
from learner.batch import TransitionBatch


def read_demos(folders: list[str], spec: EnvSpec) -> list[tuple[str, TransitionBatch]]:
    """``(key, batch)`` for every demo batch in ``folders``; ``ValueError`` names the folder and the
    problem (missing, not demos, or shaped for another env)."""
    out = []
    for folder in folders:
        path = Path(folder).resolve()
        try:
            batches = list(load_demos(path))
            for batch in batches:
                batch.validate(spec.obs_dim, spec.act_dim, spec.reward_dim)
        except (FileNotFoundError, ValueError) as e:
            raise ValueError(f"demos: {folder}: {e}") from None
        out += [(f"demo{path}:{i}", batch) for i, batch in enumerate(batches)]
    return out
