"""Learning curves for ``deploy/studies/RESULTS.md``: an eval metric vs env steps from ``metrics.jsonl``.

``python -m deploy.studies.plot_results OUT.png RUN_DIR [RUN_DIR ...] [--title T]
[--metric return|success|survival]``
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

METRICS = {
    "return": "eval return (noise-free)",
    "success": "eval success rate",
    "survival": "eval survival rate",
}


def eval_curve(run_dir: Path, metric: str = "return") -> tuple[list[float], list[int], list[float]]:
    """(wall seconds, env steps, value) of the first task's ``eval_<metric>`` at every new evaluation (a
    change in any eval figure: a plateau of one of them still gets its points).

    A resumed run appends to the same file with its clock restarted; its times are offset to follow on.
    """
    t, steps, returns, last = [], [], [], None
    offset, prev_t = 0.0, 0.0
    for line in (run_dir / "metrics.jsonl").read_text().splitlines():
        row = json.loads(line)
        if row["t"] < prev_t:
            offset += prev_t
        prev_t = row["t"]
        task = next(iter(row["tasks"].values()))
        value, evaluation = task.get(f"eval_{metric}"), tuple(task.get(f"eval_{m}") for m in METRICS)
        if value is not None and evaluation != last:
            t.append(offset + row["t"])
            steps.append(row["env_steps"])
            returns.append(value)
            last = evaluation
    return t, steps, returns


def plot(out: Path, runs: list[Path], title: str, metric: str = "return") -> None:
    """One line per run: the eval metric vs env steps, wall minutes in the second panel."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, ax_t) = plt.subplots(1, 2, figsize=(10, 4))
    for run in runs:
        t, steps, returns = eval_curve(run, metric)
        ax.plot(steps, returns, marker=".", label=run.name)
        ax_t.plot([s / 60 for s in t], returns, marker=".", label=run.name)
    ax.set(xlabel="env steps [thousands]", ylabel=METRICS[metric])
    ax.xaxis.set_major_formatter(lambda x, _pos: f"{x / 1000:g}")
    ax_t.set(xlabel="wall clock [min] on this 2-core machine")
    fig.suptitle(title)
    ax.legend(fontsize=8)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=100, bbox_inches="tight")
    plt.close(fig)


def main() -> None:
    """Parse arguments and write the PNG."""
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("out", type=Path)
    p.add_argument("runs", type=Path, nargs="+")
    p.add_argument("--title", default="")
    p.add_argument("--metric", choices=sorted(METRICS), default="return")
    args = p.parse_args()
    plot(args.out, args.runs, args.title, args.metric)


if __name__ == "__main__":
    main()
