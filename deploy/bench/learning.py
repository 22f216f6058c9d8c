"""Figure 5: wall-clock to a mean eval return >= -200 on Pendulum-v1, ``tether train`` vs SB3 DDPG.

Both run as child processes on the Pendulum config; a watcher reads the eval returns each one appends to
its JSONL file and stamps them with the wall clock since the child was launched (imports, Ray start-up
and warm-up included). The child is stopped once the threshold is reached or the cap has passed.
"""

from __future__ import annotations

import json
import math
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from deploy.bench.common import pendulum_config
from deploy.bench.sb3_ddpg import RETURN_THRESHOLD
from distributed.cluster import PROJECT_ROOT

LEARNING_GOAL = 0.5
GRACE_S = 60.0  # start-up allowance on top of the cap, and the wait for a clean stop


def _eval_return_of(task: str) -> Callable[[dict[str, Any]], float | None]:
    def extract(line: dict[str, Any]) -> float | None:
        return line.get("tasks", {}).get(task, {}).get("eval_return")

    return extract


def _sb3_return(line: dict[str, Any]) -> float | None:
    return line.get("eval_return")


def watch(
    cmd: list[str],
    jsonl: Path,
    extract: Callable[[dict[str, Any]], float | None],
    cap_s: float,
    log_path: Path,
) -> dict:
    """Run ``cmd``; the first JSONL line whose ``extract`` is >= the threshold, stamped since launch.

    Raises ``RuntimeError`` with the end of the child's output if it fails before that.
    """
    log = log_path.open("w")
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, cwd=PROJECT_ROOT, stdout=log, stderr=subprocess.STDOUT)
    seen, best, hit, last = 0, None, None, {}
    try:
        while proc.poll() is None and hit is None and time.monotonic() - t0 < cap_s + GRACE_S:
            time.sleep(0.25)
            lines = jsonl.read_text().splitlines() if jsonl.exists() else []
            for raw in lines[seen:]:
                line = json.loads(raw)
                ret = extract(line)
                if ret is None:
                    continue
                best = ret if best is None else max(best, ret)
                last = {"last_eval_run_s": line["t"], "last_eval_env_steps": line["env_steps"]}
                if ret >= RETURN_THRESHOLD and hit is None:
                    hit = {
                        "wall_s": time.monotonic() - t0,
                        "run_s": line["t"],
                        "env_steps": line["env_steps"],
                    }
            seen = len(lines)
    finally:
        _stop(proc)
        log.close()
    if hit is None and proc.returncode not in (0, -signal.SIGTERM):
        tail = "\n".join(log_path.read_text().splitlines()[-20:])
        raise RuntimeError(f"{cmd[2]} exited with {proc.returncode}:\n{tail}")
    return {"reached": hit is not None, **(hit or last), "best_eval_return": best}


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)  # tether train stops cleanly on SIGTERM
        try:
            proc.wait(GRACE_S)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def time_to_return(cap_s: float) -> dict[str, Any]:
    """Both learners on the Pendulum config, one after the other, each capped at ``cap_s`` seconds."""
    cfg = pendulum_config()
    task = cfg.all_tasks()[0].task_name
    with tempfile.TemporaryDirectory(prefix="tether-bench-") as tmp:
        run_dir = Path(tmp) / "tether"
        tether_cmd = [
            *(sys.executable, "-m", "deploy.cli", "train", "--config", "pendulum"),
            *("--run-dir", str(run_dir), "--max-seconds", str(cap_s), "--max-env-steps", "10000000"),
            *("--set", "run.progress_bar=false"),
        ]
        ours = watch(
            tether_cmd, run_dir / "metrics.jsonl", _eval_return_of(task), cap_s, Path(tmp) / "tether.log"
        )
        sb3_out = Path(tmp) / "sb3.jsonl"
        sb3_cmd = [sys.executable, "-m", "deploy.bench.sb3_ddpg", str(sb3_out), str(cap_s)]
        sb3 = watch(sb3_cmd, sb3_out, _sb3_return, cap_s, Path(tmp) / "sb3.log")
    # if SB3 never got there, its time is at least the cap, so the ratio is an upper bound
    sb3_s = sb3["wall_s"] if sb3["reached"] else cap_s
    ratio = ours["wall_s"] / sb3_s if ours["reached"] else None
    return {
        "threshold": RETURN_THRESHOLD,
        "cap_s": cap_s,
        "eval_every_s": cfg.run.eval_every_s,
        "eval_episodes": cfg.run.eval_episodes,
        "tether": ours,
        "sb3": sb3,
        "ratio": ratio,
        "goal": LEARNING_GOAL,
        "ratio_is_upper_bound": ratio is not None and not sb3["reached"],
        "goal_met": ratio is not None and ratio <= LEARNING_GOAL,
    }


# --- the side-by-side race (tether bench learning) ---------------------------------------------------

RACE_EVAL_EVERY_S = 5.0  # both sides evaluate this often (wall clock): the figures' resolution
RACE_EVAL_EPISODES = 10


# the sides of the race: tether's (with their --set overrides) and SB3's
TETHER_SIDES: dict[str, tuple[str, ...]] = {"tether": (), "tether_split": ("learner.split=true",)}
SIDE_NAMES = {
    "tether": "tether (pendulum.yaml)",
    "sb3_zoo": "SB3 DDPG, RL-Zoo hyperparameters",
    "tether_split": "tether, learner.split",
}


def _race_once(side: str, seed: int, cap_s: float, tmp: Path) -> dict[str, Any]:
    """One run of ``side`` (one of :data:`TETHER_SIDES`, or ``sb3_zoo``) with ``seed``, timed from its
    launch."""
    sets = [
        f"run.seed={seed}",
        f"run.eval_episodes={RACE_EVAL_EPISODES}",
        f"run.eval_every_s={RACE_EVAL_EVERY_S}",
    ]
    name = f"{side}-{seed}"
    if side in TETHER_SIDES:
        run_dir = tmp / name
        cmd = [
            *(sys.executable, "-m", "deploy.cli", "train", "--config", "pendulum", "--run-dir", str(run_dir)),
            *("--max-seconds", str(cap_s), "--max-env-steps", "10000000", "--rerun", "off"),
            *(a for s in [*sets, "run.progress_bar=false", *TETHER_SIDES[side]] for a in ("--set", s)),
        ]
        task = pendulum_config().all_tasks()[0].task_name
        return watch(cmd, run_dir / "metrics.jsonl", _eval_return_of(task), cap_s, tmp / f"{name}.log")
    out = tmp / f"{name}.jsonl"
    cmd = [sys.executable, "-m", "deploy.bench.sb3_ddpg", str(out), str(cap_s), "--zoo"]
    cmd += [a for s in sets for a in ("--set", s)]
    return watch(cmd, out, _sb3_return, cap_s, tmp / f"{name}.log")


def race_verdict(runs: dict[str, list[dict[str, Any]]], cap_s: float) -> dict[str, Any]:
    """Medians of each side's wall-clock to the threshold (``None`` where the median run never got there)
    and their ratio: exact, an upper bound when only SB3's median missed (SB3 took more than ``cap_s``),
    ``None`` when ours missed."""
    medians = {
        side: statistics.median([r["wall_s"] if r["reached"] else math.inf for r in rs])
        for side, rs in runs.items()
    }
    ours, peer = medians["tether"], medians["sb3_zoo"]
    ratio = None if math.isinf(ours) else ours / min(peer, cap_s)
    split = medians.get("tether_split")
    return {
        "medians_s": {side: None if math.isinf(m) else m for side, m in medians.items()},
        "ratio": ratio,
        "ratio_is_upper_bound": ratio is not None and math.isinf(peer),
        "goal_met": ratio is not None and ratio <= LEARNING_GOAL,
        # the split's median over one learner's (None: either missed, or no split side)
        "split_ratio": None if split is None or math.isinf(split) or math.isinf(ours) else split / ours,
    }


def race(seeds: Sequence[int], cap_s: float, split: bool = False) -> dict[str, Any]:
    """Tether and SB3 DDPG (RL-Zoo's hyperparameters) on Pendulum-v1 (``split``: and tether with
    ``learner.split``), alternating run by run on this machine, each capped at ``cap_s``; wall-clock from
    launch (start-up included) to the first 10-episode evaluation >= -200."""
    sides = ["tether", "sb3_zoo", *(["tether_split"] if split else [])]
    runs: dict[str, list[dict[str, Any]]] = {side: [] for side in sides}
    with tempfile.TemporaryDirectory(prefix="tether-race-") as tmp:
        for seed in seeds:
            for side in runs:
                runs[side].append({"seed": seed, **_race_once(side, seed, cap_s, Path(tmp))})
    return {
        "threshold": RETURN_THRESHOLD,
        "cap_s": cap_s,
        "eval_every_s": RACE_EVAL_EVERY_S,
        "eval_episodes": RACE_EVAL_EPISODES,
        "goal": LEARNING_GOAL,
        "runs": runs,
        **race_verdict(runs, cap_s),
    }


def race_lines(r: dict[str, Any]) -> list[str]:
    """The race as a table, for a person."""

    def cell(run: dict[str, Any]) -> str:
        if run["reached"]:
            return f"{run['wall_s']:.0f} s ({run['env_steps']:,} steps)"
        best = run["best_eval_return"]
        return f"> {r['cap_s']:.0f} s (best {'-' if best is None else f'{best:.0f}'})"

    head = (
        f"Pendulum-v1 to a {r['eval_episodes']}-episode eval >= {r['threshold']:.0f} "
        f"(evaluated every {r['eval_every_s']:.0f} s), wall-clock from launch, alternating runs"
    )
    sides = list(r["runs"])
    lines = [head, f"{'seed':<8}" + "".join(f"{SIDE_NAMES[s]:<34}" for s in sides)]
    for runs in zip(*r["runs"].values(), strict=True):
        lines.append(f"{runs[0]['seed']:<8}" + "".join(f"{cell(run):<34}" for run in runs))
    m = r["medians_s"]
    med = [f"> {r['cap_s']:.0f} s" if m[s] is None else f"{m[s]:.0f} s" for s in sides]
    lines.append(f"{'median':<8}" + "".join(f"{x:<34}" for x in med))
    ratio = "-" if r["ratio"] is None else f"{'<= ' if r['ratio_is_upper_bound'] else ''}{r['ratio']:.2f}x"
    lines.append(f"ratio of medians: {ratio}; goal <= {r['goal']}x: {'yes' if r['goal_met'] else 'NO'}")
    if "tether_split" in r["runs"]:
        split = "-" if r["split_ratio"] is None else f"{r['split_ratio']:.2f}x"
        lines.append(f"learner.split over one learner, ratio of medians: {split}")
    return lines
