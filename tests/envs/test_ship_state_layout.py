"""The ship's named state indices and observation columns match the model's state and the tasks' columns."""

from __future__ import annotations

import numpy as np
import pytest

from envs.ship import DEFAULTS, container, make_task
from envs.ship.state_layout import (
    EAST,
    GOAL_OBS_NAMES,
    HEADING,
    MOTION_OBS_NAMES,
    NORTH,
    POSE,
    POSITION,
    PSI_ERR_OBS,
    ROLL,
    ROLL_RATE,
    RUDDER,
    SHAFT,
    STATE_DIM,
    STATE_NAMES,
    SURGE,
    SWAY,
    YAW_RATE,
)


def test_every_index_names_its_state_value():
    indices = (SURGE, SWAY, YAW_RATE, NORTH, EAST, HEADING, ROLL_RATE, ROLL, RUDDER, SHAFT)
    assert [STATE_NAMES[i] for i in indices] == ["u", "v", "r", "x", "y", "psi", "p", "phi", "delta", "n"]
    assert STATE_NAMES[POSITION] == ("x", "y") and STATE_NAMES[POSE] == ("x", "y", "psi")
    assert STATE_DIM == len(set(indices)) == 10


def test_the_model_moves_the_ship_along_the_named_position():
    x = np.zeros(STATE_DIM)
    x[SURGE], x[HEADING], x[SHAFT] = 7.0, np.pi / 2, 70.0  # heading east at 7 m/s
    xdot, _ = container.container(x, np.array([0.0, 70.0]))
    assert xdot[EAST] == pytest.approx(7.0) and abs(xdot[NORTH]) < 1e-12


def test_a_goal_task_observes_the_named_columns_first():
    goal_tasks = [env_id for env_id, config in DEFAULTS.items() if config.goal is not None]
    assert len(goal_tasks) == 2
    for env_id in goal_tasks:
        names = make_task(env_id, 1).observation_names
        assert names[: len(GOAL_OBS_NAMES) + len(MOTION_OBS_NAMES)] == GOAL_OBS_NAMES + MOTION_OBS_NAMES
        assert names[PSI_ERR_OBS] == "psi_err"
