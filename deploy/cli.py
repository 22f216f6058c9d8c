"""``tether``: train, evaluate and benchmark from one command line."""

from __future__ import annotations

import argparse
import json
import logging
import os
import subprocess
import sys
import time
from pathlib import Path

from pydantic import ValidationError

from actors.rerun_log.viewer import (
    cli_overrides,
    live_web_url,
    tunnel_hint,
    view_command,
    web_url,
    web_view_command,
)
from deploy.config_loader import ConfigError, load_config, override_config, resolve_config_path
from deploy.rig.cli import add_rig_commands
from distributed.run_summary import summary_lines
from envs.documents import format_validation_error
from learner.checkpoint import CheckpointError


def _config_source(args: argparse.Namespace) -> str:
    """What a config error names: the config file, else the resumed checkpoint's config or the defaults."""
    if args.config is not None:
        return str(resolve_config_path(args.config))
    return "checkpoint config" if args.resume is not None else "defaults"


def _train(args: argparse.Namespace) -> int:
    from distributed.checkpoints import load_run_checkpoint
    from distributed.config import ExperimentConfig
    from distributed.local_run import LocalTrainer
    from distributed.run import Trainer

    overrides = list(args.set or [])
    if args.max_env_steps is not None:
        overrides.append(f"run.max_env_steps={args.max_env_steps}")
    if args.max_seconds is not None:
        overrides.append(f"run.max_seconds={args.max_seconds}")
    if args.address is not None:
        overrides.append(f"cluster.address={args.address}")
    if args.rerun is not None:
        try:
            overrides += cli_overrides(args.rerun)
        except ValueError as e:
            raise ConfigError(str(e)) from None
    if args.resume is not None:
        run_dir = Path(args.resume)
        if args.config is None:
            _, meta = load_run_checkpoint(run_dir / "checkpoint")
            base = ExperimentConfig.model_validate(meta["config"])
            cfg = override_config(base, overrides)
        else:
            cfg = load_config(args.config, overrides)
    else:
        cfg = load_config(args.config, overrides)
        stem = Path(args.config).stem if args.config else "default"
        run_dir = Path(args.run_dir or f"runs/{stem}-{time.strftime('%Y%m%d-%H%M%S')}")
    try:
        trainer_class = LocalTrainer if args.local else Trainer
        trainer = trainer_class(cfg, run_dir, resume=args.resume is not None, init_from=args.init_from)
    except ValidationError as e:  # an env validates its own config (env.kwargs) when it is built
        raise ConfigError(format_validation_error(f"{_config_source(args)}: {e.title}", e)) from None
    try:
        summary = trainer.run()
    finally:  # a run that raised (a diverged learner) has its closing lines too
        if trainer.summary is not None:
            print("\n".join(summary_lines(trainer.summary)), flush=True)
    return 1 if summary.get("gone") else 0


def _one_torch_thread() -> None:
    """Flying a policy is small-batch inference, as in every actor: one torch thread. A second one only
    spins against the envs and other processes (200 ship scenarios: 15 s on one thread, 46 s on two, at
    load 2 on the 2-core machine)."""
    import torch

    torch.set_num_threads(1)


def _eval(args: argparse.Namespace) -> int:
    _one_torch_thread()
    if args.suite or args.scenarios:
        return _eval_scenarios(args)
    import numpy as np

    from deploy.evaluate_checkpoint import evaluate_checkpoint

    result, env_id = evaluate_checkpoint(
        Path(args.checkpoint), episodes=args.episodes, seed=args.seed, task=args.task
    )
    out = {
        "env_id": env_id,
        "episodes": len(result.returns),
        "mean_return": result.mean_return,
        "std_return": float(np.std(result.returns)),
        "success_rate": result.success_rate,
        "survival_rate": result.survival_rate,
    }
    if args.json:
        print(json.dumps(out))
    else:
        m, sd = out["mean_return"], out["std_return"]
        rates = f"survived {result.survival_rate:.0%}"
        if result.success_rate is not None:
            rates = f"success {result.success_rate:.0%}, " + rates
        print(f"{env_id}: mean return {m:.2f} +- {sd:.2f} ({len(result.returns)} episodes; {rates})")
    return 0


def _eval_scenarios(args: argparse.Namespace) -> int:
    from actors.scenario_eval import run_scenarios
    from deploy.ship_eval import plot_scenario
    from distributed.checkpoints import load_policy
    from envs.ship.scenarios import load_scenarios, suite

    scenarios = suite(args.suite) if args.suite else load_scenarios(args.scenarios)
    policy, cfg, name = load_policy(Path(args.checkpoint), args.task)
    tc = next(t for t in cfg.all_tasks() if t.task_name == name)
    results, paths = run_scenarios(tc.env.id, tc.env.kwargs, policy, scenarios)
    if args.out:
        for s, r, p in zip(scenarios, results, paths, strict=True):
            plot_scenario(p, s, r, Path(args.out))
    if args.json:
        print(json.dumps([r.as_dict() for r in results]))
        return 0
    for r in results:
        ttt = "-" if r.time_to_target_s is None else f"{r.time_to_target_s:.0f} s"
        dist = (
            ""
            if r.min_distance_m is None
            else (f"min {r.min_distance_m:7.1f} m  final {r.final_distance_m:7.1f} m  to target {ttt:>7s}  ")
        )
        print(f"{r.name:24s} {'success' if r.success else 'miss':8s} {dist}contact {r.contact}")
    print(f"{sum(r.success for r in results)}/{len(results)} succeeded")
    return 0


def _view(args: argparse.Namespace) -> int:
    run_dir = Path(args.run_dir)
    if not args.web:
        return subprocess.call(view_command(run_dir))
    live = live_web_url(run_dir)
    if live is not None:  # a --rerun serve run serves its own stream
        print(f"the run serves its live recording: open {live}", flush=True)
        return 0
    command = web_view_command(run_dir, args.port, args.web_port)
    print(f"web viewer: open {web_url(args.web_port, args.port)}   (Ctrl-C stops it)", flush=True)
    print(tunnel_hint(args.web_port, args.port), flush=True)
    os.execvp(command[0], command)  # the server is this process now: Ctrl-C or SIGTERM stop it


def _bench(args: argparse.Namespace) -> int:
    if args.what == "chaos":
        from deploy.bench.chaos import main as chaos

        return chaos(
            [
                *(["--json"] if args.json else []),
                *(["--chaos-s", "90", "--resume-s", "45"] if args.quick else []),
            ]
        )
    if args.what == "learning":
        from deploy.bench.learning import race, race_lines

        seeds, cap_s = ((0,), 60.0) if args.quick else ((0, 1, 2), 240.0)
        result = race(seeds, cap_s, split=args.split)
        print(json.dumps(result) if args.json else "\n".join(race_lines(result)), flush=True)
        return 0
    if args.what == "learner":
        from deploy.bench.learner_speed import run_learner_bench

        run_learner_bench(as_json=args.json, quick=args.quick)
        return 0
    from deploy.bench.core import run_core_bench

    run_core_bench(as_json=args.json, quick=args.quick)
    return 0


def _results(args: argparse.Namespace) -> int:
    from deploy.studies.results.run import OUT, QUICK_OUT, run_results, update_readme

    _one_torch_thread()
    out = Path(args.out) if args.out else QUICK_OUT if args.quick else OUT
    start = time.monotonic()
    run_results(quick=args.quick, out=out, only=args.rows)
    if not args.quick and not args.out:
        update_readme((out / "results.md").read_text())
    print(f"results: {out / 'results.md'}, {out / 'results.json'} in {time.monotonic() - start:.0f} s")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The ``tether`` argument parser."""
    p = argparse.ArgumentParser(prog="tether", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    t = sub.add_parser("train", help="train on a local embedded Ray or an existing cluster")
    t.add_argument("--config", help="YAML file, or a name in deploy/configs/ (laptop, pendulum, ...)")
    t.add_argument(
        "--set", action="append", metavar="KEY=VALUE", help="override any field, e.g. env.id=Pendulum-v1"
    )
    t.add_argument("--run-dir", help="where checkpoints, metrics and replay go (default runs/NAME-TIME)")
    t.add_argument("--max-env-steps", type=int)
    t.add_argument("--max-seconds", type=float)
    t.add_argument(
        "--resume", metavar="RUN_DIR", help="continue a run: its checkpoint, version lineage and replay"
    )
    t.add_argument(
        "--init-from",
        metavar="CHECKPOINT",
        help="start a new run from this checkpoint's networks (empty replay), e.g. a shipped policy",
    )
    t.add_argument("--address", help="join a cluster: auto or HOST:PORT (default: start a local Ray)")
    t.add_argument(
        "--local", action="store_true", help="in this one process, without Ray (no rig, no eval scenarios)"
    )
    t.add_argument(
        "--rerun",
        nargs="+",
        metavar="MODE",
        help="save (default: RUN_DIR/rerun/*.rrd) | spawn | connect HOST:PORT | serve[=BIND] | off",
    )
    t.set_defaults(func=_train)
    v = sub.add_parser("view", help="open a run's Rerun recording in the viewer")
    v.add_argument("run_dir")
    v.add_argument("--web", action="store_true", help="serve it to a browser on 127.0.0.1 (an SSH tunnel)")
    v.add_argument("--port", type=int, default=9877, help="--web: the gRPC port the page reads")
    v.add_argument("--web-port", type=int, default=9091, help="--web: the HTTP port of the page")
    v.set_defaults(func=_view)
    e = sub.add_parser("eval", help="run the deterministic policy of a checkpoint")
    e.add_argument("--checkpoint", required=True)
    e.add_argument("--episodes", type=int, default=10)
    e.add_argument("--seed", type=int, default=0)
    e.add_argument("--task", help="which task of a multi-task checkpoint (default: the first)")
    e.add_argument("--json", action="store_true")
    e.add_argument("--suite", help="ship: a named scenario suite, e.g. ship-seed")
    e.add_argument("--scenarios", help="ship: a YAML/JSON scenario file (schema in the README)")
    e.add_argument("--out", help="ship: write one trajectory PNG per scenario here")
    e.set_defaults(func=_eval)
    add_rig_commands(sub)
    b = sub.add_parser("bench", help="benchmarks that print their figures")
    b.add_argument(
        "what",
        choices=["core", "learner", "learning", "chaos"],
        help="core: the core's figures; learner: updates/s vs a plain loop and the compute ceiling; "
        "learning: wall-clock to solve Pendulum-v1 beside SB3, 3 seeds; chaos: the fault soak",
    )
    b.add_argument("--json", action="store_true")
    b.add_argument("--quick", action="store_true", help="smaller sizes (smoke run)")
    b.add_argument("--split", action="store_true", help="learning: tether with learner.split as a third side")
    b.set_defaults(func=_bench)
    r = sub.add_parser("results", help="re-fly the shipped policies on the plan's test seeds")
    r.add_argument("--quick", action="store_true", help="a few episodes of a few rows (a smoke run)")
    r.add_argument(
        "--rows", nargs="+", default=(), metavar="ROW", help="re-fly only these; keep the other rows"
    )
    r.add_argument(
        "--out", help="results.md, .json go here (default deploy/studies/results/ and README; --quick: runs/)"
    )
    r.set_defaults(func=_results)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``tether`` console script."""
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ConfigError, CheckpointError, FileNotFoundError, ValueError) as e:
        message = format_validation_error(e.title, e) if isinstance(e, ValidationError) else e
        print(f"tether: error: {message}", file=sys.stderr)
        return 2
    except FloatingPointError as e:
        print(
            f"tether: error: training stopped, {e} (the last checkpoint holds the last finite state)",
            file=sys.stderr,
        )
        return 3


if __name__ == "__main__":
    sys.exit(main())
