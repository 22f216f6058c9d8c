"""The four registered MAV envs: Gymnasium API, determinism, bad input, info, latency, goal rules."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pydantic import ValidationError

import envs  # noqa: F401  registers tether/MAV-*
from envs.mav import ENV_IDS, goals
from envs.mav.config import MavConfig
from envs.mav.layout import OBS_DIM, POS, PPM, QUAT, VEL
from envs.mav.sim import InitialState, MavSim

NO_DR = {"randomise": False}


def vec(env_id: str, n: int, **kwargs: object) -> gym.vector.VectorEnv:
    return gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


@pytest.mark.parametrize("env_id", list(ENV_IDS))
def test_check_env_passes(env_id: str) -> None:
    check_env(gym.make(env_id).unwrapped, skip_render_check=True)


@pytest.mark.parametrize("env_id", list(ENV_IDS))
def test_info_carries_ppm_tension_wear_and_reward_terms(env_id: str) -> None:
    env = vec(env_id, 3)
    env.reset(seed=0)
    _, reward, _, _, info = env.step(np.full((3, 4), 0.5, np.float32))
    for key in (
        "ppm_us",
        "tension_mean_n",
        "tension_max_n",
        "dist_to_anchor_m",
        "wear_us",
        "obs_raw",
        "true_p",
    ):
        assert key in info
    terms = [k for k in info if k.startswith("r_") and not k.startswith("_")]
    assert len(terms) >= 3
    np.testing.assert_allclose(reward, sum(info[k] for k in terms))
    np.testing.assert_allclose(info["wear_us"], 0.5 * MavConfig().action.zeta_us)  # one step of +0.5


def _rollout(env: gym.vector.VectorEnv, seed: int, steps: int = 8) -> np.ndarray:
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(5)
    out = [obs]
    for _ in range(steps):
        obs, *_ = env.step(rng.uniform(-1, 1, (env.num_envs, 4)).astype(np.float32))
        out.append(obs)
    return np.array(out)


def test_same_seed_same_trajectory_and_single_equals_vector() -> None:
    a = _rollout(vec("tether/MAV-StringClimb-v0", 4), seed=7)
    b = _rollout(vec("tether/MAV-StringClimb-v0", 4), seed=7)
    c = _rollout(vec("tether/MAV-StringClimb-v0", 4), seed=8)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    single = gym.make("tether/MAV-StringClimb-v0")
    one = vec("tether/MAV-StringClimb-v0", 1)
    rng = np.random.default_rng(1)
    acts = rng.uniform(-1, 1, (6, 4)).astype(np.float32)
    s_obs, _ = single.reset(seed=3)
    v_obs, _ = one.reset(seed=3)
    for act in acts:
        np.testing.assert_array_equal(s_obs, v_obs[0])
        s_obs, s_r, *_ = single.step(act)
        v_obs, v_r, *_ = one.step(act[None])
        assert s_r == v_r[0]


@pytest.mark.parametrize(
    "bad", [np.array([[np.nan, 0, 0, 0]]), np.array([[np.inf, 0, 0, 0]]), np.zeros((1, 3))]
)
def test_bad_action_raises_before_touching_state(bad: np.ndarray) -> None:
    env = vec("tether/MAV-FreeFlight-v0", 1)
    env.reset(seed=0)
    sim = env.unwrapped.task.sim
    before, ppm = sim.state.p.copy(), sim.ppm.copy()
    with pytest.raises(ValueError, match=r"non-finite|shape"):
        env.step(bad)
    np.testing.assert_array_equal(sim.state.p, before)
    np.testing.assert_array_equal(sim.ppm, ppm)


def test_invalid_config_kwargs_name_the_field() -> None:
    with pytest.raises(ValidationError, match=r"string\.stiffness_n_per_m"):
        gym.make("tether/MAV-StringClimb-v0", config={"string": {"stiffness_n_per_m": 0.0}})
    with pytest.raises(ValidationError, match="radius_m"):
        gym.make("tether/MAV-CylinderClimb-v0", goal={"radius_m": -1.0})


def test_ppm_stays_in_range_and_rate_limited_through_the_env() -> None:
    env = vec("tether/MAV-StringClimb-v0", 8)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    prev = np.tile(MavConfig().action.trim_us, (8, 1))
    for _ in range(15):
        _, _, term, trunc, info = env.step(rng.choice([-50.0, -1.0, 0.3, 1.0, 50.0], (8, 4)))
        ppm = info["ppm_us"]
        assert np.all((ppm >= 1100) & (ppm <= 1900))
        live = ~(term | trunc)
        assert np.all(np.abs(ppm - prev)[live] <= 200.0 + 1e-9)
        prev = env.unwrapped.task.sim.ppm.copy()


@pytest.mark.parametrize("hz", [10.0, 20.0, 50.0])
def test_other_control_rates_step(hz: float) -> None:
    env = vec("tether/MAV-StringClimb-v0", 2, config={"control_hz": hz})
    obs, _ = env.reset(seed=0)
    obs, *_ = env.step(np.zeros((2, 4), np.float32))
    assert obs.shape == (2, OBS_DIM) and np.all(np.isfinite(obs))
    assert env.unwrapped.task.cfg.substeps == round(500 / hz)


def _still_sim(latency_s: float, hz: float) -> MavSim:
    cfg = MavConfig(control_hz=hz, randomisation={"enabled": False}, action={"latency_s": latency_s})
    sim = MavSim(1, cfg)
    z = np.zeros((3, 1))
    q = np.array([[0.0], [0.0], [0.0], [1.0]])
    sim.reset(
        np.ones(1, bool),
        np.random.default_rng(0),
        InitialState(np.array([[0.0], [0.0], [1.5]]), q, z, z, sim.cast.trim[None]),
    )
    return sim


def test_a_start_without_a_pose_or_a_hang_offset_is_refused() -> None:
    sim = MavSim(1, MavConfig(randomisation={"enabled": False}))
    z = np.zeros((3, 1))
    start = InitialState(None, None, z, z, sim.cast.trim[None])
    with pytest.raises(ValueError, match="needs p and q, or hang_xy"):
        sim.reset(np.ones(1, bool), np.random.default_rng(0), start)


@pytest.mark.parametrize(("latency_s", "hz", "lag_steps"), [(0.0, 5.0, 0), (0.04, 5.0, 0), (0.05, 20.0, 1)])
def test_action_latency_delays_the_actuators(latency_s: float, hz: float, lag_steps: int) -> None:
    sim = _still_sim(latency_s, hz)
    f_trim = sim.state.f[0, 0]
    sim.step(np.array([[-1.0, 0, 0, 0]]))
    moved_after_one = sim.state.f[0, 0] < f_trim - 1e-6
    assert moved_after_one == (lag_steps == 0)
    for _ in range(lag_steps):
        sim.step(np.zeros((1, 4)))
    assert sim.state.f[0, 0] < f_trim - 1e-6


def _obs(p: tuple[float, float, float], v_z: float = 0.0) -> np.ndarray:
    obs = np.zeros((1, OBS_DIM))
    obs[0, POS], obs[0, QUAT.stop - 1], obs[0, VEL.start + 2] = p, 1.0, v_z
    obs[0, PPM] = MavConfig().action.trim_us
    return obs


def test_goal_rules_from_geometry_only() -> None:
    cfg = MavConfig()
    prev = np.asarray(cfg.action.trim_us)[None]
    ax, ay, az = cfg.room.anchor_m
    h, length = cfg.string.attach_height_m, cfg.string.length_m
    terms, done = goals.string_climb(_obs((ax, ay, 1.0), v_z=0.5), prev, cfg, goals.StringClimbGoal())
    assert terms["r_height"][0] == pytest.approx(1.0 - (az - length - h)) and terms["r_climb"][0] == 0.0
    assert not done[0] and terms["r_wear"][0] == 0.0
    ceiling = _obs((ax, ay, cfg.room.box_max_m[2] - cfg.room.ceiling_margin_m + 0.01), v_z=1.0)
    terms, done = goals.string_climb(ceiling, prev, cfg, goals.StringClimbGoal())
    held = goals.string_climb(_obs((ax, ay, 2.0)), prev, cfg, goals.StringClimbGoal())[0]
    # a crash into the ceiling is worth less than holding a lower height for the next step or two
    assert done[0] and sum(t[0] for t in terms.values()) < 2 * sum(t[0] for t in held.values())
    _, done = goals.string_climb(_obs((ax, ay, 0.01)), prev, cfg, goals.StringClimbGoal())
    assert done[0]  # floor
    ff = goals.FreeFlightGoal()
    slack = _obs((ax, ay, az - h - (length - 0.1)))
    taut = _obs((ax, ay, az - h - (length - 0.01)))
    assert not goals.free_flight(slack, prev, cfg, ff)[1][0] and goals.free_flight(taut, prev, cfg, ff)[1][0]
    off_axis = 2.0 * math.tan(math.radians(ff.cone_half_angle_deg)) + 0.01
    assert goals.free_flight(_obs((ax + off_axis, ay, az - 2.0)), prev, cfg, ff)[1][0]  # left the cone
    cyl = goals.CylinderClimbGoal()
    gate = goals.gate_height(cfg, cyl)
    inside = goals.cylinder_climb(_obs((ax + 0.1, ay, gate + 0.1), v_z=1.0), prev, cfg, cyl)[0]
    outside = goals.cylinder_climb(_obs((ax + 0.8, ay, gate + 0.1), v_z=1.0), prev, cfg, cyl)[0]
    below = goals.cylinder_climb(_obs((ax + 0.8, ay, gate - 0.1), v_z=1.0), prev, cfg, cyl)[0]
    assert inside["r_height"][0] == pytest.approx(0.1) and inside["r_outside"][0] == 0.0
    assert outside["r_height"][0] == 0.0 and outside["r_outside"][0] < 0.0
    assert below["r_height"][0] == 0.0 and below["r_outside"][0] == 0.0
    wp = goals.WaypointGoal()
    at = goals.waypoint(_obs(wp.waypoint_m), prev, cfg, wp)[0]
    away = goals.waypoint(_obs((wp.waypoint_m[0] + 0.3, wp.waypoint_m[1], wp.waypoint_m[2])), prev, cfg, wp)[
        0
    ]
    assert at["r_hover"][0] == pytest.approx(wp.hover_weight)
    assert 0.0 < away["r_approach"][0] < at["r_approach"][0]


@pytest.mark.parametrize("goal_name", ["string_climb", "cylinder_climb", "free_flight", "waypoint"])
def test_tilt_limit_ends_the_episode_where_the_rigs_safety_layer_would(goal_name: str) -> None:
    from hardware_actor.safety import SafetyLimits, tilt_rad

    cfg, limit = MavConfig(), SafetyLimits().tilt_max_rad
    reward = getattr(goals, goal_name)
    goal_cls = {"string_climb": goals.StringClimbGoal, "cylinder_climb": goals.CylinderClimbGoal}
    goal_cls |= {"free_flight": goals.FreeFlightGoal, "waypoint": goals.WaypointGoal}
    limited, unlimited = goal_cls[goal_name](max_tilt_deg=math.degrees(limit)), goal_cls[goal_name]()
    ax, ay, az = cfg.room.anchor_m
    prev = np.asarray(cfg.action.trim_us)[None]
    for tilt in (limit - 0.01, limit + 0.01, math.radians(150.0)):
        obs = _obs((ax, ay, az - 2.0))
        q = 2.5 * np.array([math.sin(tilt / 2), 0.0, 0.0, math.cos(tilt / 2)])  # not unit: as mocap may send
        obs[0, QUAT] = q
        rig_trips = tilt_rad(q) > limit
        assert bool(reward(obs, prev, cfg, limited)[1][0]) == rig_trips == (tilt > limit)
        assert not reward(obs, prev, cfg, unlimited)[1][0]  # no limit: tilt alone never ends an episode
    with pytest.raises(ValidationError, match="max_tilt_deg"):
        goals.StringClimbGoal(max_tilt_deg=0.0)


def test_free_flight_starts_slack_near_hover_and_autoresets() -> None:
    env = vec("tether/MAV-FreeFlight-v0", 64, **NO_DR)
    obs, _ = env.reset(seed=0)
    task = env.unwrapped.task
    raw = task.sim.observe_raw()
    assert np.all(goals.distance_to_anchor(raw, task.cfg) < task.cfg.string.length_m - 0.5)
    assert np.all(np.abs(raw[:, PPM] - np.asarray(task.cfg.action.trim_us)) <= 50.0)
    np.testing.assert_allclose(task.normaliser.raw(obs), raw, atol=1e-4)
    ended = np.zeros(64, bool)
    for _ in range(25):
        _, _, term, trunc, info = env.step(np.zeros((64, 4), np.float32))
        if (term | trunc).any():
            assert "final_obs" in info
        ended |= term
    assert ended.any()  # unstable hover: some MAVs lean on the string or leave the cone


def test_waypoint_succeeds_after_holding_near_it_without_a_break() -> None:
    from envs.mav.tasks import MavTask

    rows = np.ones(4, bool)
    rng = np.random.default_rng(0)
    always = MavTask(4, "waypoint", goal={"hover_radius_m": 50.0, "hold_s": 1.0}, randomise=False)
    never = MavTask(4, "waypoint", goal={"hover_radius_m": 1e-6, "hold_s": 1.0}, randomise=False)
    for task in (always, never):
        task.reset(rows, rng)
    hold = np.zeros((4, 4))
    flags = []
    for _ in range(6):  # 5 Hz: the 5th step completes 1 s at the waypoint
        flags.append(always.step(hold)[2]["success"].copy())
        assert not never.step(hold)[2]["success"].any()
    assert [bool(f.all()) for f in flags] == [False] * 4 + [True, True]
    assert never.held_s.max() == 0.0
    always.reset(np.array([True, False, False, False]), rng)
    assert always.held_s[0] == 0.0 and always.held_s[1] == pytest.approx(1.2)
