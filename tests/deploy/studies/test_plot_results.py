"""Learning curves read ``metrics.jsonl`` as a run (and its resumes) wrote it."""

from __future__ import annotations

import json
from pathlib import Path

from deploy.studies.plot_results import eval_curve


def _row(t: float, steps: int, ret: float | None, success: float | None) -> str:
    task = {"eval_return": ret, "eval_success": success, "eval_survival": None}
    return json.dumps({"t": t, "env_steps": steps, "tasks": {"ship": task}})


def test_a_plateau_keeps_its_points_and_a_resume_follows_on(tmp_path: Path) -> None:
    rows = [
        _row(1.0, 10, None, None),  # before the first evaluation
        _row(2.0, 20, 5.0, 0.8),
        _row(3.0, 30, 5.0, 0.8),  # the same evaluation, reported again
        _row(4.0, 40, 6.0, 0.8),  # a new evaluation at the same success rate
        _row(1.0, 50, 7.0, 0.9),  # resumed: the clock restarted
    ]
    (tmp_path / "metrics.jsonl").write_text("\n".join(rows) + "\n")
    t, steps, success = eval_curve(tmp_path, "success")
    assert steps == [20, 40, 50] and success == [0.8, 0.8, 0.9]
    assert t == [2.0, 4.0, 5.0]
