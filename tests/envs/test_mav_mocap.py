"""The mocap estimator: derivatives from poses only, latency, noise, and agreement with the true state."""

from __future__ import annotations

import numpy as np

from envs.mav import quat
from envs.mav.config import MavConfig, MocapConfig
from envs.mav.goals import StringClimbGoal
from envs.mav.layout import ACC, ALPHA, OMEGA, POS, QUAT, VEL
from envs.mav.mocap import MocapEstimator, noisy_pose
from envs.mav.sim import MavSim
from envs.mav.tasks import hanging_start

ALL = np.ones(1, bool)


def _trajectory(t: float) -> tuple[np.ndarray, np.ndarray]:
    """Analytic pose: p = (sin t, t^2, 0), yaw angle 0.5 t^2 (so w_z = t, alpha_z = 1)."""
    p = np.array([[np.sin(t)], [t * t], [0.0]])
    return p, quat.from_rotation_vector(np.array([[0.0], [0.0], [0.5 * t * t]]))


def _stream(cfg: MocapConfig, seconds: float) -> tuple[MocapEstimator, list[np.ndarray]]:
    est = MocapEstimator(1, cfg)
    est.reset(ALL, *_trajectory(0.0))
    outputs = []
    for k in range(1, round(seconds * cfg.rate_hz) + 1):
        est.push(*_trajectory(k / cfg.rate_hz))
        outputs.append(est.output(np.zeros(1, np.int64))[0])
    return est, outputs


def test_estimator_recovers_derivatives_from_poses() -> None:
    _, out = _stream(MocapConfig(), 1.0)
    last, dt = out[-1], 0.01
    t = 1.0 - dt / 2  # a backward difference is centred half a period back
    np.testing.assert_allclose(last[VEL], [np.cos(t), 2 * t, 0.0], atol=1e-4)
    np.testing.assert_allclose(last[ACC], [-np.sin(1.0 - dt), 2.0, 0.0], atol=2e-2)
    np.testing.assert_allclose(last[OMEGA], [0.0, 0.0, t], atol=1e-6)
    np.testing.assert_allclose(last[ALPHA], [0.0, 0.0, 1.0], atol=1e-6)
    assert last[QUAT][3] >= 0.0


def test_reported_accelerations_are_differentiated_velocities() -> None:
    for cfg in (MocapConfig(), MocapConfig(filter_hz=15.0)):
        _, out = _stream(cfg, 0.5)
        v = np.array([o[VEL] for o in out])
        a = np.array([o[ACC] for o in out])
        dv = np.diff(v, axis=0) * cfg.rate_hz
        smooth = 1.0 if not cfg.filter_hz else 1.0 - np.exp(-2 * np.pi * cfg.filter_hz / cfg.rate_hz)
        np.testing.assert_allclose(a[1:], a[:-1] + smooth * (dv - a[:-1]), atol=1e-9)


def test_latency_reports_older_estimates() -> None:
    est, out = _stream(MocapConfig(), 0.3)
    delayed = est.output(np.array([3]))[0]
    np.testing.assert_allclose(delayed, out[-4])


def test_world_frame_angular_velocity_matches_rotated_body_rates() -> None:
    """A constant body rate about x on a yawed body: the world-frame estimate is R w_body."""
    body, world = MocapEstimator(1, MocapConfig()), MocapEstimator(1, MocapConfig(angular_frame="world"))
    q = quat.from_rotation_vector(np.array([[0.0], [0.0], [0.7]]))
    step = quat.from_rotation_vector(np.array([[0.02], [0.0], [0.0]]))  # 2 rad/s body x at 100 Hz
    for est in (body, world):
        est.reset(ALL, np.zeros((3, 1)), q)
        est.push(np.zeros((3, 1)), quat.multiply(q, step))
    w_body = body.output(np.zeros(1, np.int64))[0][OMEGA]
    w_world = world.output(np.zeros(1, np.int64))[0][OMEGA]
    np.testing.assert_allclose(w_body, [2.0, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(w_world, quat.rotation_matrix(q)[:, :, 0] @ w_body, atol=1e-9)


def test_pose_noise_has_the_configured_size() -> None:
    n = 20000
    rng = np.random.default_rng(1)
    p, q = np.zeros((3, n)), np.tile([[0.0], [0.0], [0.0], [1.0]], n)
    pn, qn = noisy_pose(p, q, np.full(n, 2e-4), np.full(n, 0.002), rng.standard_normal((6, n)))
    assert abs(np.std(pn) - 2e-4) < 1e-5
    assert abs(np.std(quat.to_rotation_vector(qn)) - 0.002) < 1e-4


def test_sim_observation_tracks_the_true_state_without_noise() -> None:
    cfg = MavConfig(
        randomisation={"enabled": False}, mocap={"sigma_pos_m": 0.0, "sigma_rot_rad": 0.0, "latency_s": 0.0}
    )
    sim = MavSim(1, cfg)

    rng = np.random.default_rng(0)
    init = hanging_start(sim, StringClimbGoal(swing_m=0.3), 1, rng)
    sim.reset(ALL, rng, init)
    for _ in range(5):
        sim.step(np.zeros((1, 4)))
        obs = sim.observe_raw()[0]
        np.testing.assert_allclose(obs[POS], sim.state.p[:, 0], atol=1e-12)
        np.testing.assert_allclose(obs[VEL], sim.state.v[:, 0], atol=0.02)
        np.testing.assert_allclose(obs[ACC], sim.physics.acc[:, 0], atol=0.1)
        np.testing.assert_allclose(obs[OMEGA], sim.state.w[:, 0], atol=0.05)
