"""``tether rig fly``: fly a checkpoint's policy, without exploration noise, on the rig or its emulator.

Every transition flown goes to ``OUT/transitions.spool`` (source ``real``: a test flight is real data too)
and every episode to ``OUT/episodes.jsonl`` as it ends, in the rig actor's format. The rig env gets the
task's MAV config and goal, so rate, action cast, reward and termination are those the policy was trained
on; the emulator flies the run's own emulated MAV (``rig.emulator_mav``) when its config has one.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from distributed.checkpoints import load_policy
from distributed.config import ExperimentConfig
from distributed.rig_config import check_single_frame
from envs.mav import ENV_IDS
from envs.mav.config import MavConfig
from hardware_actor.actor import EpisodeReport, fly_to_spool
from hardware_actor.episode_log import EpisodeLog
from hardware_actor.rig_env import cli_confirm
from hardware_actor.session import RigPorts, open_rig
from hardware_actor.spool import TransitionSpool

FLY_ACTOR_ID = "fly"


@dataclass(frozen=True)
class FlightPlan:
    """What a checkpoint's run config says about flying one of its tasks on the rig."""

    env_id: str
    env_config: MavConfig  # the task's MAV config: control rate and action cast, as trained
    goal: dict[str, Any]  # the task's goal fields: reward and termination, as trained
    emulated_mav: MavConfig | None  # the run's emulated MAV (rig.emulator_mav); None: the emulator's own
    max_episode_steps: int | None  # rig.max_episode_steps, else the task's; None: the env id's default
    gamma: float
    n_step: int


def flight_plan(cfg: ExperimentConfig, task_name: str) -> FlightPlan:
    """The plan for ``task_name`` of ``cfg``; ``ValueError`` if it is not a MAV task or stacks frames."""
    task = next(t for t in cfg.all_tasks() if t.task_name == task_name)
    if task.env.id not in ENV_IDS:
        raise ValueError(f"task {task_name!r} is {task.env.id}: only the MAV tasks {sorted(ENV_IDS)} fly")
    check_single_frame(task_name, task.env.kwargs)
    rig = cfg.rig if cfg.rig is not None and cfg.rig.task in (None, task_name) else None
    kwargs = task.env.kwargs
    rig_steps = rig.max_episode_steps if rig is not None else None
    return FlightPlan(
        env_id=task.env.id,
        env_config=MavConfig.model_validate(kwargs.get("config") or {}),
        goal=dict(kwargs.get("goal") or {}),
        emulated_mav=rig.emulated_mav() if rig is not None and rig.emulate else None,
        max_episode_steps=rig_steps or kwargs.get("max_episode_steps"),
        gamma=task.agent.gamma,
        n_step=task.agent.n_step,
    )


def fly_checkpoint(
    checkpoint: Path, out: Path, episodes: int, ports: RigPorts, estop: Callable[[], bool], *,
    task: str | None = None, max_episode_steps: int | None = None, confirm: Callable[[], bool] = cli_confirm,
    say: Callable[[str], None] = print,
) -> list[EpisodeReport]:  # fmt: skip
    """Fly ``episodes`` noise-free episodes of ``checkpoint``'s policy and keep them in ``out``;
    ``max_episode_steps`` shortens them (a first short test flight), default the plan's.

    Refuses (``FileExistsError``) an ``out`` that already holds a flown episode, so two policies' episodes
    never share one log (an empty log, from a flight stopped before its first episode, is reused)."""
    log_path = out / "episodes.jsonl"
    if log_path.exists() and log_path.stat().st_size > 0:
        raise FileExistsError(f"{out} already holds a flight ({log_path.name}): give a new folder")
    policy, cfg, name = load_policy(checkpoint, task)
    plan = flight_plan(cfg, name)
    if ports.emulate and ports.emulated_mav is None:
        ports = replace(ports, emulated_mav=plan.emulated_mav)
    say(f"flying {name} ({plan.env_id}, {plan.env_config.control_hz:g} Hz) from {checkpoint}, no noise")
    spool, episode_log = TransitionSpool(out, FLY_ACTOR_ID), EpisodeLog(log_path)
    if damage := spool.damage():
        say(damage)

    def logged(report: EpisodeReport) -> None:
        say(report.line(episode_log.append(report)["episode"]))

    try:
        with open_rig(
            ports, plan.env_id, estop, confirm=confirm,
            max_episode_steps=max_episode_steps or plan.max_episode_steps,
            config=plan.env_config, goal=plan.goal,
        ) as rig:  # fmt: skip
            reports = fly_to_spool(
                rig.env, lambda obs, _raw: policy.act(obs[None])[0], spool, episodes, source="real",
                gamma=plan.gamma, n_step=plan.n_step, on_episode=logged,
            )  # fmt: skip
    finally:
        spool.close()
        episode_log.close()
    say(summary(reports, out))
    return reports


def summary(reports: list[EpisodeReport], out: Path) -> str:
    """One line: episodes, real transitions, mean return and its standard error, safety trips."""
    if not reports:
        return f"no episode flown; {out} holds nothing new"
    r = np.array([rep.reward for rep in reports])
    se = r.std(ddof=1) / np.sqrt(len(r)) if len(r) > 1 else float("nan")
    trips = dict(Counter(rep.safety for rep in reports if rep.safety is not None))
    steps = sum(rep.steps for rep in reports)
    return (
        f"flew {len(r)} episodes, {steps} real transitions: return {r.mean():.2f} +- {se:.2f} "
        f"(min {r.min():.2f}, max {r.max():.2f}); safety trips {trips}; kept in {out}"
    )
