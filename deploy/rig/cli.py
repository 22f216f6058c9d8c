"""``tether rig ...``: commands for the rig laptop (emulator, e-stop, demonstrations).

Thin: each action parses its arguments and calls into ``hardware_actor``.
"""

from __future__ import annotations

import argparse
import signal
import threading
from pathlib import Path
from typing import Any

DEFAULT_TASK = "tether/MAV-StringClimb-v0"


def add_rig_commands(sub: Any) -> None:
    """Register the ``rig`` subcommand and its actions on the ``tether`` parser."""
    rig = sub.add_parser("rig", help="the real rig: emulator, e-stop, demonstrations")
    actions = rig.add_subparsers(dest="rig_command", required=True)
    em = actions.add_parser("emulate", help="run the rig emulator (pty serial + UDP or ROS mocap)")
    em.add_argument("--mocap-port", type=int, default=9870, help="UDP port the merged mocap goes to")
    em.add_argument("--ros", action="store_true", help="publish the three topics on a private roscore")
    em.add_argument("--seed", type=int, default=0)
    em.add_argument("--drop", type=float, default=0.0, help="chance a mocap frame is lost")
    em.add_argument("--delay-ms", type=float, default=0.0, help="extra mocap transport delay")
    em.add_argument("--fault", action="append", default=[], metavar="KIND@AT[+DUR]",
                    help="pause | freeze | cut at AT s for DUR s, e.g. cut@5+2 (repeatable)")  # fmt: skip
    em.add_argument("--duration", type=float, help="stop after this many seconds (default: Ctrl-C)")
    em.add_argument("--time-scale", type=float, default=1.0,
                    help="run faster than real time; the actor needs the same rig.time_scale")  # fmt: skip
    em.add_argument("--firmware-lib", type=Path, help="a built librigcore.so (default: build and cache)")
    em.set_defaults(func=_emulate)
    st = actions.add_parser("stop", help="e-stop: write the stop file the running rig env polls")
    st.add_argument("--stop-file", type=Path, help="default: $TETHER_STOP_FILE or ~/.tether/STOP")
    st.add_argument("--clear", action="store_true", help="remove the stop file (re-arm the rig)")
    st.set_defaults(func=_stop)
    rec = actions.add_parser("record", help="fly scripted demonstrations and store them as source=demo")
    rec.add_argument("--out", type=Path, required=True, help="demo spool folder (load_demos reads it)")
    rec.add_argument("--episodes", type=int, default=1)
    rec.add_argument("--max-steps", type=int, help="steps per episode (default: the task's)")
    rec.add_argument("--task", default=DEFAULT_TASK)
    rec.add_argument("--emulate", action="store_true", help="fly the emulator in this process")
    rec.add_argument("--serial", help="the Arduino's port (real rig)")
    rec.add_argument("--mocap-port", type=int, default=9870)
    rec.add_argument("--auto-reset", action="store_true", help="start when hanging still, no prompt")
    rec.add_argument("--stop-file", type=Path, help="default: $TETHER_STOP_FILE or ~/.tether/STOP")
    rec.add_argument("--firmware-lib", type=Path)
    rec.add_argument("--time-scale", type=float, default=1.0, help="emulator only: as rig emulate's")
    rec.set_defaults(func=_record)
    fly = actions.add_parser("fly", help="fly a checkpoint's policy without noise; keep every transition")
    fly.add_argument("--checkpoint", type=Path, required=True, help="a run checkpoint or best/ folder")
    fly.add_argument("--task", help="task name in the checkpoint (default: its first)")
    fly.add_argument("--out", type=Path, required=True, help="new folder: transitions.spool, episodes.jsonl")
    fly.add_argument("--episodes", type=int, default=10)
    fly.add_argument("--max-steps", type=int, help="steps per episode (default: the run's)")
    fly.add_argument(
        "--emulate", action="store_true", help="fly the emulator here (the run's rig.emulator_mav, if any)"
    )
    fly.add_argument("--serial", help="the Arduino's port (real rig)")
    fly.add_argument("--mocap-port", type=int, default=9870)
    fly.add_argument("--seed", type=int, default=0, help="emulator only: its world's seed")
    fly.add_argument("--stop-file", type=Path, help="default: $TETHER_STOP_FILE or ~/.tether/STOP")
    fly.add_argument("--firmware-lib", type=Path)
    fly.add_argument("--time-scale", type=float, default=1.0, help="emulator only: as rig emulate's")
    fly.set_defaults(func=_fly)
    faults = actions.add_parser("faults", help="fly the fault matrix on the emulator and print it")
    faults.add_argument("--rows", nargs="+", metavar="ROW", help="some rows only (default: all)")
    faults.add_argument("--firmware-lib", type=Path)
    faults.add_argument("--json", action="store_true", help="one JSON object per row instead of the table")
    faults.set_defaults(func=_faults)


def _emulate(args: argparse.Namespace) -> int:
    from hardware_actor.clock import RigClock
    from hardware_actor.emulator.service import EmulateOptions, Fault, run_emulator
    from hardware_actor.session import firmware_library

    try:
        faults = tuple(Fault.parse(f) for f in args.fault)
        RigClock(args.time_scale)
    except ValueError as e:
        raise SystemExit(f"tether rig emulate: {e}") from None
    opts = EmulateOptions(
        args.mocap_port, args.seed, args.drop, args.delay_ms / 1000.0, faults, args.ros, args.duration,
        args.time_scale,
    )  # fmt: skip
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    run_emulator(opts, firmware_library(args.firmware_lib), stop, lambda line: print(line, flush=True))
    return 0


def _stop(args: argparse.Namespace) -> int:
    from hardware_actor.estop import clear_stop, default_stop_file, request_stop

    path = args.stop_file or default_stop_file()
    if args.clear:
        print(f"{'removed' if clear_stop(path) else 'no stop file at'} {path}")
    else:
        request_stop(path)
        print(f"e-stop raised: {path} (re-arm with: tether rig stop --clear)")
    return 0


def _record(args: argparse.Namespace) -> int:
    from hardware_actor.actor import fly_to_spool
    from hardware_actor.demo import DEMO, ClimbScript
    from hardware_actor.estop import EStop, default_stop_file
    from hardware_actor.rig_env import cli_confirm
    from hardware_actor.session import AUTO_RESET_ON_EMULATOR, RigPorts, open_rig
    from hardware_actor.spool import TransitionSpool

    if args.emulate and args.auto_reset:
        raise SystemExit(f"tether rig record --emulate --auto-reset: {AUTO_RESET_ON_EMULATOR}")

    ports = RigPorts(
        args.emulate, args.serial, args.mocap_port, firmware_lib=args.firmware_lib, time_scale=args.time_scale
    )
    estop = EStop(args.stop_file or default_stop_file())
    spool = TransitionSpool(args.out, DEMO)
    if damage := spool.damage():
        print(damage)
    with estop.on_sigint(), open_rig(
        ports, args.task, estop, confirm=cli_confirm, auto_reset=args.auto_reset,
        max_episode_steps=args.max_steps,
    ) as rig:  # fmt: skip
        act = ClimbScript(rig.env.cfg.ppm_step_us)
        numbers = iter(range(1, args.episodes + 1))
        reports = fly_to_spool(
            rig.env, act, spool, args.episodes, source=DEMO,
            on_episode=lambda report: print(report.line(next(numbers)), flush=True),
        )  # fmt: skip
    spool.close()
    steps = sum(r.steps for r in reports)
    print(f"recorded {len(reports)} episodes, {steps} demo transitions in {args.out}")
    return 0


def _fly(args: argparse.Namespace) -> int:
    from deploy.rig.fly import fly_checkpoint
    from hardware_actor.estop import EStop, default_stop_file
    from hardware_actor.session import RigPorts
    from learner.checkpoint import CheckpointError

    for flag, value in (("--episodes", args.episodes), ("--max-steps", args.max_steps)):
        if value is not None and value < 1:
            raise SystemExit(f"tether rig fly: {flag} must be at least 1, got {value}")
    ports = RigPorts(
        args.emulate, args.serial, args.mocap_port, seed=args.seed, firmware_lib=args.firmware_lib,
        time_scale=args.time_scale,
    )  # fmt: skip
    estop = EStop(args.stop_file or default_stop_file())
    try:
        with estop.on_sigint():
            fly_checkpoint(
                args.checkpoint, args.out, args.episodes, ports, estop, task=args.task,
                max_episode_steps=args.max_steps,
            )  # fmt: skip
    except (CheckpointError, FileExistsError, ValueError) as e:
        raise SystemExit(f"tether rig fly: {e}") from None
    return 0


def _faults(args: argparse.Namespace) -> int:
    import json

    from deploy.rig.faults.matrix import ROWS, run_rows, table

    unknown = sorted(set(args.rows or []) - set(ROWS))
    if unknown:
        raise SystemExit(f"tether rig faults: unknown rows {unknown}; the rows are {sorted(ROWS)}")
    rows = run_rows(args.rows, args.firmware_lib)
    if args.json:
        for r in rows:
            print(
                json.dumps(
                    {"fault": r.fault, "expected": r.expected, "observed": r.observed, "passed": r.passed}
                )
            )
    else:
        print(table(rows))
    failed = [r.fault for r in rows if not r.passed]
    print(f"{len(rows) - len(failed)} of {len(rows)} rows pass" + (f"; failed: {failed}" if failed else ""))
    return 1 if failed else 0
