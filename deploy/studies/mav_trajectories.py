"""Example MAV trajectories of a checkpoint as a PNG: height and distance from the anchor's vertical over
time, one line per episode, with the waypoint and its hover radius when the goal has one.

    python -m deploy.studies.mav_trajectories deploy/policies/MAV-Waypoint-v0 runs/wp.png --episodes 8
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from actors.policy import LocalPolicy
from actors.rollout import Rollout, noise_free, space_box
from distributed.checkpoints import load_policy
from envs.batched import inner_task
from envs.factory import make_vector_env
from envs.mav.tasks import MavTask


@dataclass(frozen=True)
class Trajectories:
    """Observed positions ``(T, N, 3)`` (NaN after an episode ended), the period and the waypoint."""

    positions: NDArray[np.float64]
    period_s: float
    anchor_m: tuple[float, float, float]
    waypoint_m: tuple[float, float, float] | None
    hover_radius_m: float | None


def record(env_id: str, env_kwargs: dict, policy: LocalPolicy, *, episodes: int, seed: int) -> Trajectories:
    """Run one noise-free episode per env and keep its observed (mocap) positions."""
    env = make_vector_env(env_id, episodes, **env_kwargs)
    try:
        task = inner_task(env)
        if not isinstance(task, MavTask):
            raise TypeError(f"{env_id} is not a MAV task (its task is a {type(task).__name__})")
        rollout = Rollout(env, noise_free(policy), space_box(env))
        rollout.reset(seed=seed)
        running, rows = np.ones(episodes, bool), []
        while running.any():
            s = rollout.step()
            p = s.info["obs_raw"][:, :3].astype(np.float64)
            p[~running] = np.nan
            rows.append(p)
            running &= ~s.done
    finally:
        env.close()
    goal = task.goal
    return Trajectories(
        np.array(rows),
        1.0 / task.cfg.control_hz,
        task.cfg.room.anchor_m,
        getattr(goal, "waypoint_m", None),
        getattr(goal, "hover_radius_m", None),
    )


def plot(traj: Trajectories, out: Path, title: str) -> None:
    """Two panels against time: height, and distance from the anchor's vertical (or from the waypoint)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.arange(1, len(traj.positions) + 1) * traj.period_s
    p = traj.positions
    fig, (ax_z, ax_d) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    ax_z.plot(t, p[:, :, 2], lw=1)
    ax_z.set_ylabel("height z [m]")
    if traj.waypoint_m is not None:
        wp = np.asarray(traj.waypoint_m)
        ax_z.axhline(wp[2], color="k", ls="--", lw=1, label="waypoint")
        ax_d.plot(t, np.linalg.norm(p - wp, axis=2), lw=1)
        ax_d.axhline(traj.hover_radius_m or 0.0, color="k", ls="--", lw=1, label="hover radius")
        ax_d.set_ylabel("distance to waypoint [m]")
        ax_z.legend(loc="lower right")
        ax_d.legend(loc="upper right")
    else:
        ax_d.plot(t, np.hypot(p[:, :, 0] - traj.anchor_m[0], p[:, :, 1] - traj.anchor_m[1]), lw=1)
        ax_d.set_ylabel("off the anchor's vertical [m]")
    ax_d.set_xlabel("time [s]")
    ax_z.set_title(title)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main() -> None:
    """Record ``--episodes`` episodes of a checkpoint and write the PNG."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("checkpoint", type=Path)
    p.add_argument("out", type=Path)
    p.add_argument("--episodes", type=int, default=8)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--title", default="")
    args = p.parse_args()
    policy, cfg, name = load_policy(args.checkpoint)
    tc = next(t for t in cfg.all_tasks() if t.task_name == name)
    traj = record(tc.env.id, tc.env.kwargs, policy, episodes=args.episodes, seed=args.seed)
    plot(traj, args.out, args.title or f"{name}, {args.episodes} episodes, seed {args.seed}")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
