"""The 10-value container-ship state of MSS ``container.m``, and the goal tasks' first observation columns."""

from __future__ import annotations

STATE_NAMES: tuple[str, ...] = (
    "u", "v", "r",  # surge and sway speed, m/s; yaw rate, rad/s (body frame)
    "x", "y", "psi",  # position north and east, m; heading, rad
    "p", "phi",  # roll rate, rad/s; roll angle, rad
    "delta", "n",  # rudder angle, rad; shaft speed, rpm
)  # fmt: skip
STATE_DIM = len(STATE_NAMES)  # 10

SURGE, SWAY, YAW_RATE = 0, 1, 2
NORTH, EAST, HEADING = 3, 4, 5
ROLL_RATE, ROLL = 6, 7
RUDDER, SHAFT = 8, 9
POSITION = slice(NORTH, EAST + 1)  # (x, y), m
POSE = slice(NORTH, HEADING + 1)  # (x, y, psi)

GOAL_OBS_NAMES: tuple[str, ...] = ("x_err", "y_err", "d_dot", "psi_err")  # a goal task's first columns
MOTION_OBS_NAMES: tuple[str, ...] = ("u", "v", "r", "rudder")  # then these (and "shaft" if it is controlled)
PSI_ERR_OBS = GOAL_OBS_NAMES.index("psi_err")  # 3: the heading error to the target, / pi
