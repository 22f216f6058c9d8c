"""The sim + real study's figures: each arm's return on the (emulated) rig against the real transitions
it has flown, from the rig actor's ``SPOOL_DIR/episodes.jsonl``.

    python -m deploy.policies.sim_real_study OUT.png real-only=runs/sr_real mix-50=runs/sr_mix50 ...

Prints, per arm, the real transitions flown, the mean return of the last ``--window`` episodes, and the
real transitions after which its running mean first reached the first arm's final return (the first arm
is the reference: real-only), and after which it stayed at or above it to the end (a first crossing can
be one lucky stretch of episodes), and the learner updates per real transition (from the run's
``metrics.jsonl``: arms are comparable only at similar ratios). A run directory's rig spool is
``RUN_DIR/spool``.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class ArmCurve:
    """One arm: real transitions flown after each episode and that episode's return."""

    name: str
    real_steps: np.ndarray
    returns: np.ndarray
    updates: int | None = None  # the learner's updates at the run's last metrics row (None: no metrics)

    def running_mean(self, window: int) -> np.ndarray:
        """Mean of the last ``window`` episode returns after each episode (fewer at the start)."""
        sums = np.cumsum(np.concatenate([[0.0], self.returns]))
        lo = np.maximum(np.arange(1, len(self.returns) + 1) - window, 0)
        return (sums[1:] - sums[lo]) / (np.arange(1, len(self.returns) + 1) - lo)

    def steps_to_reach(self, target: float, window: int) -> int | None:
        """Real transitions after which the running mean first reached ``target`` (None: never)."""
        hit = np.flatnonzero(self.running_mean(window) >= target)
        return int(self.real_steps[hit[0]]) if hit.size else None

    def steps_to_hold(self, target: float, window: int) -> int | None:
        """Real transitions after which the running mean stayed >= ``target`` (None: it ends below it)."""
        below = np.flatnonzero(self.running_mean(window) < target)
        if below.size and below[-1] == len(self.returns) - 1:
            return None
        return int(self.real_steps[below[-1] + 1]) if below.size else int(self.real_steps[0])


def load_arm(name: str, run_dir: Path) -> ArmCurve:
    """The curve of ``run_dir``'s rig; raises ``ValueError`` naming the file if it has no episode."""
    path = run_dir / "spool" / "episodes.jsonl"
    try:
        rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    except (OSError, json.JSONDecodeError) as e:
        raise ValueError(f"{path}: cannot read the rig's episode log ({e})") from None
    if not rows:
        raise ValueError(f"{path}: no episode flown")
    return ArmCurve(
        name,
        np.array([r["real_steps"] for r in rows]),
        np.array([r["reward"] for r in rows]),
        final_updates(run_dir / "metrics.jsonl"),
    )


def final_updates(metrics: Path) -> int | None:
    """The learner's update count in the last complete row of a run's ``metrics.jsonl`` (None: no such
    file). A line still being written (no newline yet) is not a row."""
    try:
        lines = [line for line in metrics.read_text().split("\n")[:-1] if line.strip()]
    except FileNotFoundError:
        return None
    try:
        return int(json.loads(lines[-1])["updates"]) if lines else None
    except (json.JSONDecodeError, KeyError, TypeError) as e:
        raise ValueError(f"{metrics}: cannot read the last row's update count ({e})") from None


def plot(arms: list[ArmCurve], out: Path, window: int, title: str) -> None:
    """Running mean of the rig return vs real transitions flown, one line per arm."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for arm in arms:
        ax.plot(arm.real_steps, arm.running_mean(window), label=arm.name)
    ax.set_xlabel("real transitions flown (rig emulator)")
    ax.set_ylabel(f"rig return, mean of last {window} episodes")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=120)


def main() -> None:
    """Print the study's table and write its figure."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("out", type=Path)
    p.add_argument("arms", nargs="+", metavar="NAME=RUN_DIR", help="the first arm is the reference")
    p.add_argument("--window", type=int, default=10, help="episodes per running mean")
    p.add_argument("--title", default="MAV string climb, 5 Hz: sim + real")
    args = p.parse_args()
    try:
        arms = [load_arm(name, Path(d)) for name, _, d in (a.partition("=") for a in args.arms)]
    except ValueError as e:
        raise SystemExit(f"sim_real_study: {e}") from None
    ref = arms[0]
    target = float(ref.running_mean(args.window)[-1])
    print(f"reference {ref.name}: final return {target:.1f} after {ref.real_steps[-1]} real transitions")

    def fewer(n: int | None) -> str:
        return "" if n is None else f" ({ref.real_steps[-1] / max(n, 1):.1f} x fewer)"

    def per_real(arm: ArmCurve) -> str:
        if arm.updates is None:
            return ""
        return f"; {arm.updates} updates, {arm.updates / arm.real_steps[-1]:.1f} per real transition"

    for arm in arms:
        reached, held = arm.steps_to_reach(target, args.window), arm.steps_to_hold(target, args.window)
        print(
            f"{arm.name}: {len(arm.returns)} episodes, {arm.real_steps[-1]} real transitions, final "
            f"{arm.running_mean(args.window)[-1]:.1f}, reached {target:.1f} after {reached}{fewer(reached)}, "
            f"held it from {held}{fewer(held)}{per_real(arm)}"
        )
    plot(arms, args.out, args.window, args.title)


if __name__ == "__main__":
    main()
