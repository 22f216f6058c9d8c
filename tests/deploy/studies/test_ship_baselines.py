"""The opening-manoeuvre check of a policy's misses."""

from __future__ import annotations

import pytest

from deploy.studies.ship_baselines import passing_openings, reference_policies, ship_config
from envs.ship.baselines import HoldRudder
from envs.ship.scenarios import Point, Scenario, Start

pytestmark = pytest.mark.slow  # flies whole suites of episodes: in make test, not the unit tier

OA = "tether/Ship-ObstacleAvoidance-v0"
KWARGS = {"max_episode_steps": 120, "ship": {"control_period_s": 5.0}, "obstacles": {"range_m": 1500.0}}


def _scenario(name: str, obstacles: list[tuple[float, float, float, float]]) -> Scenario:
    return Scenario(
        name=name, start=Start(x=0.0, y=0.0, psi=0.0), target=Point(x=3000.0, y=0.0), obstacles=obstacles
    )


def test_a_wall_dead_ahead_is_missed_straight_and_passed_after_a_held_turn():
    # 4.2 km of travel in 600 s: straight ahead meets the 1.2 km wall 2.5 km north; circling stays short of it
    wall = _scenario("wall", [(2500.0, -600.0, 2500.0, 600.0)])
    open_sea = _scenario("open", [])
    passing = passing_openings(OA, KWARGS, HoldRudder(0.0), [wall, open_sea])
    assert list(passing) == ["wall"]  # the open sea is not a miss
    assert (1.0, 600.0) in passing["wall"] and (-1.0, 600.0) in passing["wall"]
    assert (0.5, 30.0) not in passing["wall"]  # 30 s of half rudder then straight still meets the wall


def test_a_policy_without_misses_has_nothing_to_check():
    assert passing_openings(OA, KWARGS, HoldRudder(0.0), [_scenario("open", [])]) == {}


def test_reference_policies_steer_to_the_target_only_where_the_task_has_one():
    assert set(reference_policies(OA, KWARGS)) == {"straight", "full_rudder"}
    assert set(reference_policies("tether/Ship-PathPlanning-v0", {})) == {
        "straight",
        "full_rudder",
        "steer_to_target",
    }


def test_ship_config_reads_the_kwargs_under_a_frame_stack_and_refuses_a_mav_env():
    config = ship_config(OA, {**KWARGS, "frame_stack": 2})
    assert config.ship.control_period_s == 5.0 and config.obstacles is not None and config.goal is None
    with pytest.raises(TypeError, match="tether/MAV-StringClimb-v0 is not a ship task"):
        ship_config("tether/MAV-StringClimb-v0", {})
