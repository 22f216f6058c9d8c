"""``tether bench chaos``: train the ship and the MAV with two replay shards while parts of the run are
killed, SIGKILL the whole run, resume it, and check the data.

The run (``deploy/configs/multitask.yaml`` with ``replay.shards: 2``) trains in a child process; a thread
in it kills, at random times, sim actors, a replay shard, the weight store and the evaluation task
(``kills`` in all). The parent SIGKILLs the child after ``chaos_s``, reads the replay left on disk,
resumes the run with ``tether train --resume`` for ``resume_s`` and checks: every transition on disk is
valid (finite, discount ``gamma^m`` for ``m <= n_step``, a window shorter than ``n_step`` only where an
episode ended, the MAV's position moving no faster than it can between ``obs`` and ``next_obs``); no
idempotency key is stored twice; the rows lost to the SIGKILL are at most what one persist interval holds;
the resumed run continues the weight versions and the replay; and it still learns (its final checkpoint,
evaluated per task on the run's evaluation episodes, above the uniform-random policy on the same ones, in
every task or in those the plan names).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import signal
import subprocess
import sys
import threading
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from actors.evaluate import evaluate
from deploy.config_loader import load_config
from distributed.config import ExperimentConfig
from distributed.persistence import SegmentLog
from distributed.run import Trainer
from envs.mav.config import MavConfig
from envs.mav.layout import POS
from envs.mav.normalise import ObservationNormaliser

ROOT = Path(__file__).resolve().parents[2]
OVERRIDES = [
    "replay.shards=2", "replay.persist_interval_s=1.0", "replay.min_size=500", "run.eval_every_s=20",
    "run.eval_episodes=8", "run.checkpoint_every_s=10", "run.status_every_s=1", "run.call_timeout_s=10",
    "run.max_env_steps=null", "run.progress_bar=false", "rerun.mode=off", "actors.warmup_steps=500",
]  # fmt: skip
MAV_SPEED_M_S = 10.0  # far above anything the tethered MAV reaches between two observations


@dataclass(frozen=True)
class ChaosPlan:
    """How long the run trains under kills, how many kills, and how long the resumed run trains."""

    chaos_s: float = 240.0
    kills: int = 12
    resume_s: float = 90.0
    seed: int = 0
    learning_tasks: tuple[str, ...] | None = None  # the tasks that must beat random at the end; None: all


def chaos_config() -> ExperimentConfig:
    """The soak's run: the multitask config (ship + MAV) with two shards and short intervals."""
    return load_config("multitask", OVERRIDES)


class Chaos:
    """Kills parts of a running :class:`Trainer` at random times (in the trainer's process)."""

    def __init__(self, trainer: Trainer, plan: ChaosPlan, log_path: Path) -> None:
        self.trainer, self.plan, self.log_path = trainer, plan, log_path
        self.rng = random.Random(plan.seed)

    def run(self) -> None:
        import ray

        t = self.trainer
        while not hasattr(t, "store") or not all(task.actors for task in t.tasks.values()):
            time.sleep(0.2)  # the trainer is still starting
        gaps = np.diff(
            np.sort(self.rng.sample(range(10, int(10 * self.plan.chaos_s * 0.8)), self.plan.kills))
        )
        kinds = ["sim actor", "shard", "weight store", "evaluation"] * math.ceil(self.plan.kills / 4)
        self.rng.shuffle(kinds)
        time.sleep(2.0)
        for kind, gap in zip(kinds, [10, *gaps], strict=False):
            time.sleep(gap / 10)
            target = self._kill(kind, ray)
            with self.log_path.open("a") as f:
                f.write(json.dumps({"t": time.time(), "kind": kind, "target": target}) + "\n")

    def _kill(self, kind: str, ray: Any) -> str:
        t = self.trainer
        if kind == "sim actor":
            task = self.rng.choice(list(t.tasks.values()))
            i = self.rng.randrange(len(task.actors))
            ray.kill(task.actors[i], no_restart=False)
            return f"{task.name}-sim-{i}"
        if kind == "shard":
            k = self.rng.randrange(len(t.shards))
            ray.kill(t.shards[k], no_restart=False)
            return f"shard-{k}"
        if kind == "weight store":
            ray.kill(t.store, no_restart=False)
            return "weight store"
        running = [task for task in t.tasks.values() if task.eval_ref is not None]
        if not running:
            return "evaluation (none running)"
        ray.cancel(running[0].eval_ref, force=True)
        return f"evaluation of {running[0].name}"


def _child(run_dir: Path, plan: ChaosPlan) -> None:
    """The run under chaos (killed from outside by the parent)."""
    trainer = Trainer(chaos_config(), run_dir)
    threading.Thread(target=Chaos(trainer, plan, run_dir / "chaos.jsonl").run, daemon=True).start()
    trainer.run()


def _metrics(run_dir: Path) -> list[dict[str, Any]]:
    path = run_dir / "metrics.jsonl"
    return [json.loads(x) for x in path.read_text().splitlines() if x.strip()] if path.exists() else []


def check_replay(run_dir: Path, cfg: ExperimentConfig) -> dict[str, Any]:
    """Read every shard's log as a restarting shard would and check every transition on it."""
    tasks = {t.task_name: t for t in cfg.all_tasks()}
    rows: dict[str, int] = dict.fromkeys(tasks, 0)
    pruned, corrupt, keys, dup_keys, bad = 0, 0, set(), 0, []
    for shard_dir in sorted((run_dir / "replay").glob("shard-*")):
        log = SegmentLog(
            shard_dir, segment_rows=cfg.replay.segment_rows, interval_s=cfg.replay.persist_interval_s
        )
        for task, batch, key in log.replay():
            rows[task] += len(batch)
            if key is not None:
                dup_keys += key in keys
                keys.add(key)
            bad += _invalid(batch, tasks[task])
        pruned += sum(log.pruned.values())
        corrupt += log.corrupt_records
        log.close()
    return {"rows": rows, "pruned": pruned, "corrupt_records": corrupt, "duplicate_keys": dup_keys,
            "invalid": bad[:20], "invalid_count": len(bad)}  # fmt: skip


def _invalid(batch: Any, task: Any) -> list[str]:
    """What is wrong with the transitions of one batch (empty if nothing)."""
    out = []
    try:
        batch.validate()
    except ValueError as e:
        return [f"{task.task_name}: {e}"]
    n, gamma = task.agent.n_step, task.agent.gamma
    m = np.rint(np.log(batch.discount) / np.log(gamma)).astype(int)
    if not np.allclose(batch.discount, gamma**m, rtol=1e-5) or m.min() < 1 or m.max() > n:
        out.append(f"{task.task_name}: a discount outside gamma^1..gamma^{n}")
    if np.any((m < n) & ~(batch.terminated | batch.truncated)):
        out.append(f"{task.task_name}: a window shorter than n_step where no episode ended")
    if task.env.id.startswith("tether/MAV-"):
        mav = MavConfig.model_validate(task.env.kwargs.get("config") or {})
        raw = ObservationNormaliser(mav).raw
        jump = np.linalg.norm(raw(batch.next_obs)[:, POS] - raw(batch.obs)[:, POS], axis=1)
        if np.any(jump > MAV_SPEED_M_S * m / mav.control_hz + 0.1):
            out.append(
                f"{task.task_name}: obs -> next_obs moves faster than the MAV can (a window over a reset)"
            )
    return out


def _random_baseline(cfg: ExperimentConfig) -> dict[str, float]:
    """Each task's mean return of the uniform-random policy on the run's own evaluation episodes."""
    from distributed.evaluation import EVAL_SEED_OFFSET

    class UniformRandom:
        def __init__(self, act_dim: int) -> None:
            self.rng, self.act_dim = np.random.default_rng(0), act_dim

        def act(self, obs: np.ndarray) -> np.ndarray:
            return self.rng.uniform(-1.0, 1.0, (len(obs), self.act_dim)).astype(np.float32)

    out = {}
    for t in cfg.all_tasks():
        result = evaluate(t.env.id, UniformRandom(_act_dim(t)), episodes=cfg.run.eval_episodes,
                          seed=cfg.run.seed + EVAL_SEED_OFFSET, env_kwargs=t.env.kwargs)  # fmt: skip
        out[t.task_name] = result.mean_return
    return out


def _final_evaluation(run_dir: Path, cfg: ExperimentConfig) -> dict[str, float]:
    """Each task's mean return of the resumed run's final checkpoint, on the run's evaluation episodes."""
    from deploy.evaluate_checkpoint import evaluate_checkpoint
    from distributed.evaluation import EVAL_SEED_OFFSET

    seed, episodes = cfg.run.seed + EVAL_SEED_OFFSET, cfg.run.eval_episodes
    return {
        t.task_name: evaluate_checkpoint(
            run_dir / "checkpoint", episodes=episodes, seed=seed, task=t.task_name
        )[0].mean_return
        for t in cfg.all_tasks()
    }


def _act_dim(task: Any) -> int:
    from envs.factory import make_vector_env

    env = make_vector_env(task.env.id, 1, **task.env.kwargs)
    try:
        return int(env.single_action_space.shape[0])
    finally:
        env.close()


def run_chaos(plan: ChaosPlan, run_dir: Path, say: Any = print) -> dict[str, Any]:
    """The whole soak; returns its figures (also written to ``RUN_DIR/chaos_report.json``)."""
    cfg = chaos_config()
    run_dir.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    cmd = [sys.executable, "-m", "deploy.bench.chaos", "--child", str(run_dir),
           "--chaos-s", str(plan.chaos_s), "--kills", str(plan.kills), "--seed", str(plan.seed)]  # fmt: skip
    say(f"chaos: training {plan.chaos_s:.0f} s with {plan.kills} kills (ship + MAV, 2 replay shards)")
    child_log = run_dir / "chaos_child.log"  # a file, not a pipe: an unread pipe fills and stalls the run
    with child_log.open("w") as log:
        child = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=log, stderr=subprocess.STDOUT,
                                 start_new_session=True)  # fmt: skip
    started, kills_log = time.monotonic(), run_dir / "chaos.jsonl"

    def kills_done() -> int:
        return len(kills_log.read_text().splitlines()) if kills_log.exists() else 0

    # chaos_s of training, and on a slow machine (a late start) on until every kill has been made
    while child.poll() is None and time.monotonic() - started < 3 * plan.chaos_s:
        if time.monotonic() - started >= plan.chaos_s and kills_done() >= plan.kills:
            break
        time.sleep(1.0)
    if child.poll() is not None:
        raise RuntimeError(f"the run under chaos ended early: {child_log.read_text()[-3000:]}")
    os.killpg(child.pid, signal.SIGKILL)  # the whole run, Ray's processes included, at once
    child.wait()
    before = _metrics(run_dir)
    reported = before[-1]["env_steps"] if before else 0
    kills = [json.loads(x) for x in kills_log.read_text().splitlines()] if kills_log.exists() else []
    on_disk = check_replay(run_dir, cfg)
    held = sum(on_disk["rows"].values()) + on_disk["pruned"]
    rate = reported / max(before[-1]["t"] if before else plan.chaos_s, 1.0)  # rows per second of the run
    versions_before = {n: t["version"] for n, t in before[-1]["tasks"].items()} if before else {}
    say(f"chaos: SIGKILLed after {len(kills)} kills; {held} rows on disk, {reported} last reported")
    resume = subprocess.run(
        [sys.executable, "-m", "deploy.cli", "train", "--resume", str(run_dir), "--max-seconds",
         str(plan.resume_s)],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=plan.resume_s + 300,
    )  # fmt: skip
    after = _metrics(run_dir)[len(before) :]
    final = check_replay(run_dir, cfg)
    last = after[-1] if after else {}
    chaos_end = before[-1] if before else {}
    random_returns = _random_baseline(cfg)
    evals = _final_evaluation(run_dir, cfg)
    report = {
        "plan": asdict(plan),
        "kills": len(kills),
        "kinds": sorted({k["kind"] for k in kills}),
        "rows_reported_before_sigkill": reported,
        "rows_on_disk_after_sigkill": held,
        "rows_lost": max(0, reported - held),
        "rows_one_persist_interval": int(rate * cfg.replay.persist_interval_s) + 1,
        "invalid_transitions": final["invalid_count"],
        "invalid_examples": final["invalid"],
        "duplicate_keys": final["duplicate_keys"],
        "corrupt_records": final["corrupt_records"],
        "resume_returncode": resume.returncode,
        "versions_before": versions_before,
        "versions_after": {n: t["version"] for n, t in last.get("tasks", {}).items()},
        "rows_after_resume": sum(final["rows"].values()) + final["pruned"],
        "eval_return": evals,
        "random_return": random_returns,
        "remote_failures": chaos_end.get("remote_failures", {}),  # under chaos
        "actor_restarts": {n: t.get("actor_restarts") for n, t in chaos_end.get("tasks", {}).items()},
    }
    judged = random_returns if plan.learning_tasks is None else plan.learning_tasks
    report["learning"] = bool(judged) and all(
        evals.get(n) is not None and evals[n] > random_returns[n] for n in judged
    )
    report["passed"] = (
        report["kills"] >= plan.kills and report["invalid_transitions"] == 0 and report["duplicate_keys"] == 0
        and report["rows_lost"] <= report["rows_one_persist_interval"] and resume.returncode == 0
        and all(report["versions_after"].get(n, 0) > v for n, v in versions_before.items())
        and report["rows_after_resume"] > held and report["learning"]
    )  # fmt: skip
    if resume.returncode != 0:
        report["resume_tail"] = (resume.stdout + resume.stderr)[-3000:]
    (run_dir / "chaos_report.json").write_text(json.dumps(report, indent=1))
    return report


def format_report(r: dict[str, Any]) -> str:
    """The soak's figures, one per line."""
    lines = [
        f"kills                      {r['kills']} ({', '.join(r['kinds'])})",
        f"rows lost to the SIGKILL   {r['rows_lost']} (a persist interval ~{r['rows_one_persist_interval']})",
        f"invalid transitions        {r['invalid_transitions']}",
        f"keys stored twice          {r['duplicate_keys']}",
        f"corrupt records            {r['corrupt_records']}",
        f"versions before -> after   {r['versions_before']} -> {r['versions_after']}",
        f"rows on disk: kill, end    {r['rows_on_disk_after_sigkill']}, {r['rows_after_resume']}",
        f"last eval vs random        {r['eval_return']} vs {r['random_return']}",
        f"under chaos: remote calls  {r['remote_failures']} failed; actor restarts {r['actor_restarts']}",
        f"passed                     {r['passed']}",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--child", type=Path, help=argparse.SUPPRESS)
    p.add_argument("--run-dir", type=Path, default=Path("runs/chaos"))
    p.add_argument("--chaos-s", type=float, default=ChaosPlan.chaos_s)
    p.add_argument("--kills", type=int, default=ChaosPlan.kills)
    p.add_argument("--resume-s", type=float, default=ChaosPlan.resume_s)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    plan = ChaosPlan(args.chaos_s, args.kills, args.resume_s, args.seed)
    if args.child is not None:
        _child(args.child, plan)
        return 0
    report = run_chaos(plan, args.run_dir)
    print(json.dumps(report) if args.json else format_report(report))
    return 0 if report["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
