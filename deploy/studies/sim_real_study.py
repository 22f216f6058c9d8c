"""The sim + real study's figures: each arm's return on the (emulated) rig against the real transitions
it has flown, from the rig actor's ``SPOOL_DIR/episodes.jsonl``.

    python -m deploy.studies.sim_real_study OUT.png real-only=runs/sr_real mix-50=runs/sr_mix50 ...

Prints, per arm, the real transitions flown, the mean return of the last ``--window`` episodes, and the
real transitions after which its running mean first reached the first arm's final return (the first arm
is the reference: real-only), and after which it stayed at or above it to the end (a first crossing can
be one lucky stretch of episodes), and the learner updates per real transition (from the run's
``metrics.jsonl``: arms are comparable only at similar ratios). A run directory's rig spool is
``RUN_DIR/spool``; an arm may also be an episode log itself (``NAME=FILE.jsonl``, e.g. the kept logs in
``deploy/studies/logs/``). ``--flights FILE`` adds a panel of noise-free test flights of
checkpoints (``tether rig fly``): a JSON object ``{arm: [[real transitions, mean, standard error], ...]}``.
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


def load_arm(name: str, source: Path, tilt_penalty: float = 0.0) -> ArmCurve:
    """The curve of a run directory's rig, or of an episode log file (``*.jsonl``: no update count);
    raises ``ValueError`` naming the file if it cannot be read or has no episode. ``tilt_penalty`` is
    added back to every episode the rig's safety layer ended for tilt: it scores an arm whose goal had
    ``max_tilt_deg`` (a crash penalty there) as arms without it were scored."""
    path = source if source.suffix == ".jsonl" else source / "spool" / "episodes.jsonl"
    try:
        rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    except (OSError, json.JSONDecodeError) as e:
        raise ValueError(f"{path}: cannot read the rig's episode log ({e})") from None
    if not rows:
        raise ValueError(f"{path}: no episode flown")
    return ArmCurve(
        name,
        np.array([r["real_steps"] for r in rows]),
        np.array([r["reward"] + tilt_penalty * (r.get("safety") == "tilt") for r in rows]),
        None if source.suffix == ".jsonl" else final_updates(source / "metrics.jsonl"),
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


def parse_reference(text: str) -> tuple[float, int]:
    """``"7.0@22576"`` -> (7.0, 22576); ``argparse.ArgumentTypeError`` names a malformed value."""
    value, sep, steps = text.partition("@")
    try:
        if not sep:
            raise ValueError
        return float(value), int(steps)
    except ValueError:
        msg = f"--reference {text!r}: expected RETURN@REAL (e.g. 7.0@22576)"
        raise argparse.ArgumentTypeError(msg) from None


def load_flights(path: Path) -> dict[str, np.ndarray]:
    """``{arm: (n, 3) array of [real transitions, mean, standard error]}``; ``ValueError`` names a bad one."""
    try:
        raw = json.loads(path.read_text())
        flights = {str(k): np.asarray(v, dtype=float).reshape(-1, 3) for k, v in raw.items()}
    except (OSError, json.JSONDecodeError, AttributeError, TypeError, ValueError) as e:
        raise ValueError(f"{path}: not a flights file {{arm: [[real, mean, se], ...]}} ({e})") from None
    return flights


def plot(
    arms: list[ArmCurve],
    out: Path,
    window: int,
    title: str,
    flights: dict[str, np.ndarray] | None = None,
    target: float | None = None,
) -> None:
    """Running mean of the rig return vs real transitions flown, one line per arm, and the ``target``
    return dashed; with ``flights``, a second panel of noise-free checkpoint flights (mean +- s.e.)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2 if flights else 1, figsize=(13 if flights else 7, 4), squeeze=False)
    ax = axes[0, 0]
    if flights:
        fx = axes[0, 1]
        for name, pts in flights.items():
            fx.errorbar(pts[:, 0], pts[:, 1], yerr=pts[:, 2], marker="o", capsize=3, label=name)
        fx.set_xlabel("real transitions flown before the checkpoint")
        fx.set_ylabel("noise-free rig return (mean +- s.e.)")
        fx.set_title("test flights of checkpoints")
        fx.grid(alpha=0.3)
        fx.legend(fontsize=8)
    for arm in arms:
        ax.plot(arm.real_steps, arm.running_mean(window), label=arm.name)
    if target is not None:
        ax.axhline(target, color="k", ls="--", lw=1, label=f"reference final return {target:.1f}")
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
    p.add_argument(
        "--reference",
        type=parse_reference,
        metavar="RETURN@REAL",
        help="judge against this final return after that many real transitions (a real-only arm whose "
        "log is not on this machine) instead of the first arm's",
    )
    p.add_argument("--window", type=int, default=10, help="episodes per running mean")
    p.add_argument("--title", default="MAV string climb, 5 Hz: sim + real")
    p.add_argument("--flights", type=Path, help="JSON of noise-free checkpoint flights: a second panel")
    p.add_argument(
        "--tilt-penalty",
        type=float,
        default=0.0,
        help="add this back to each episode ended by a tilt trip (the crash penalty of a goal with "
        "max_tilt_deg), to compare with arms whose goal had none",
    )
    args = p.parse_args()
    try:
        arms = [
            load_arm(name, Path(d), args.tilt_penalty) for name, _, d in (a.partition("=") for a in args.arms)
        ]
        flights = load_flights(args.flights) if args.flights else None
    except ValueError as e:
        raise SystemExit(f"sim_real_study: {e}") from None
    if args.reference is None:
        target, ref_steps = float(arms[0].running_mean(args.window)[-1]), int(arms[0].real_steps[-1])
    else:
        target, ref_steps = args.reference
    print(f"reference: final return {target:.1f} after {ref_steps} real transitions")

    def fewer(n: int | None) -> str:
        return "" if n is None else f" ({ref_steps / max(n, 1):.1f} x fewer)"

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
    plot(arms, args.out, args.window, args.title, flights, target)


if __name__ == "__main__":
    main()
