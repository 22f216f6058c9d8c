"""The MAV trajectory figure: recorded positions stop at each episode's end; the PNG is written."""

from __future__ import annotations

import numpy as np

from deploy.studies.mav_trajectories import plot, record
from envs.mav.baselines import ThrottleHold


def test_records_until_each_episode_ends_and_plots(tmp_path) -> None:
    kwargs = {"randomise": False, "max_episode_steps": 6, "goal": {"waypoint_m": (0.0, 0.0, 1.4)}}
    traj = record("tether/MAV-Waypoint-v0", kwargs, ThrottleHold(1100.0), episodes=3, seed=0)
    assert traj.waypoint_m == (0.0, 0.0, 1.4) and traj.hover_radius_m == 0.1 and traj.period_s == 0.2
    assert traj.positions.shape[1:] == (3, 3) and 1 <= len(traj.positions) <= 6
    assert np.isfinite(traj.positions[0]).all()  # the first step is always recorded
    z = traj.positions[:, 0, 2]
    assert z[np.isfinite(z)][-1] < z[0]  # released at idle throttle, it falls
    plot(traj, tmp_path / "wp.png", "test")
    assert (tmp_path / "wp.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    hanging = record(
        "tether/MAV-StringClimb-v0", {"max_episode_steps": 3}, ThrottleHold(1100.0), episodes=2, seed=0
    )
    assert hanging.waypoint_m is None and hanging.positions.shape == (3, 2, 3)
    plot(hanging, tmp_path / "climb.png", "test")
    assert (tmp_path / "climb.png").stat().st_size > 1000
