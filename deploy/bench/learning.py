"""Figure 5: wall-clock to a mean eval return >= -200 on Pendulum-v1, ``tether train`` vs SB3 DDPG.

Both run as child processes on the Pendulum config; a watcher reads the eval returns each one appends to
its JSONL file and stamps them with the wall clock since the child was launched (imports, Ray start-up
and warm-up included). The child is stopped once the threshold is reached or the cap has passed.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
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
