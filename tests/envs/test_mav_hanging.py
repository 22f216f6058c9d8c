"""A MAV hanging on its string with the motors idle settles, randomised or not (the rig emulator's start)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from envs.mav import quat
from envs.mav.config import MavConfig
from envs.mav.goals import StringClimbGoal
from envs.mav.layout import OMEGA
from envs.mav.params import MavParams
from envs.mav.physics import MavPhysics, MavState
from envs.mav.sim import MavSim
from envs.mav.tasks import hanging_start

IDLE_US = 1100.0


def hang(n: int, randomise: bool, ppm_motor: float = IDLE_US, swing_m: float = 0.1) -> MavSim:
    """N MAVs hanging at rest (random swing offset), both motors at ``ppm_motor``."""
    sim = MavSim(n, MavConfig(randomisation={"enabled": randomise}))
    rng = np.random.default_rng(3)
    init = hanging_start(sim, StringClimbGoal(swing_m=swing_m), n, rng)
    init.ppm[:, :2] = ppm_motor
    sim.reset(np.ones(n, bool), rng, init)
    return sim


def tilt_deg(sim: MavSim) -> np.ndarray:
    """Angle (N,) between body z and world z."""
    q = sim.state.q
    return np.degrees(np.arccos(np.clip(1.0 - 2.0 * (q[0] ** 2 + q[1] ** 2), -1.0, 1.0)))


def rate_relative_to_string(sim: MavSim) -> np.ndarray:
    """|w - w_string| (N,), world frame: the body's rotation apart from swinging with the string."""
    s, r_att = (
        sim.state,
        np.stack([-sim.params.com_offset[0], -sim.params.com_offset[1], sim.params.attach_height]),
    )
    rot = quat.rotation_matrix(s.q)
    e = s.p + np.einsum("ijn,jn->in", rot, r_att) - np.asarray(sim.cfg.room.anchor_m)[:, None]
    d = np.linalg.norm(e, axis=0)
    w_world = np.einsum("ijn,jn->in", rot, s.w)
    v_att = s.v + np.cross(w_world, np.einsum("ijn,jn->in", rot, r_att), axis=0)
    w_string = np.cross(e, v_att, axis=0) / d**2
    return np.linalg.norm(w_world - w_string, axis=0)


def test_randomised_mavs_hanging_at_idle_settle() -> None:
    """30 s at idle: no spin-up, no tumble, and the body settles on its string. The bounds: the
    equilibrium tilt is at most atan(|CoM offset| / h_att) = atan(4.2 mm / 10 mm) = 23 deg plus a 4 deg
    string lean from the draft; the string swing (sqrt(2) 0.1 m start offset + 0.2 m draft lean on 2.9 m)
    turns the body at most 0.125 rad * sqrt(g / L) = 0.23 rad/s."""
    sim, steps = hang(64, randomise=True), round(30 * 5.0)
    rate, tilt, own = np.zeros((steps, 64)), np.zeros((steps, 64)), np.zeros((steps, 64))
    for k in range(steps):
        stats = sim.step(np.zeros((64, 4)))
        if k == 0:  # started at rest on its own string: no catch or launch
            assert stats.tension_max.max() < 1.2 * (sim.params.mass * 9.81).max()
        rate[k], tilt[k], own[k] = (
            np.linalg.norm(sim.state.w, axis=0),
            tilt_deg(sim),
            rate_relative_to_string(sim),
        )
    assert tilt.max() < 30.0
    assert rate.max() < 0.25
    assert own[-50:].max() < 0.06  # last 10 s: only the string swing drives it; mocap noise is 0.28 rad/s
    assert np.abs(sim.state.w[2]).max() < 0.05  # no yaw spin-up


def test_nominal_mav_hanging_at_idle_is_still_within_mocap_noise() -> None:
    """Randomisation off: the true body stays at rest, and the observed rates are mocap noise only,
    sigma_w = sqrt(2) sigma_theta / dt per axis (spec §4.3)."""
    sim = hang(256, randomise=False, swing_m=0.0)
    omega = []
    for _ in range(25):
        sim.step(np.zeros((256, 4)))
        omega.append(sim.observe_raw()[:, OMEGA])
    assert np.abs(sim.state.w).max() < 1e-6 and np.abs(sim.state.v).max() < 1e-6
    cfg = sim.cfg
    sigma = math.sqrt(2) * cfg.mocap.sigma_rot_rad * cfg.mocap.rate_hz
    assert np.std(omega) == pytest.approx(sigma, rel=0.1)
    assert abs(np.mean(omega)) < 0.05 * sigma


def test_trim_moment_is_the_disturbance_at_hover_thrust_and_zero_at_idle() -> None:
    """The randomised constant moment is an unmodelled trim error: it scales with the total thrust."""
    cfg = MavConfig(randomisation={"enabled": False}, disturbance={"moment_n_m": (1e-4, -2e-4, 5e-5)})
    params = MavParams.nominal(cfg, 2)
    params.rot_damping[:] = 0.0
    state = MavState.zeros(2)
    a = cfg.airframe
    state.f[:, 1] = (a.mass_kg * cfg.gravity_m_s2 / 2 - a.c2_n) / a.c1_n_per_hz  # hover frequency
    phys = MavPhysics(cfg, params, state)
    with_moment = phys._wing_loads(np.repeat(np.eye(3)[:, :, None], 2, axis=2))[1]
    params.moment_dist[:] = 0.0
    phys.refresh()
    without = phys._wing_loads(np.repeat(np.eye(3)[:, :, None], 2, axis=2))[1]
    np.testing.assert_allclose(with_moment[:, 0] - without[:, 0], 0.0, atol=1e-15)
    np.testing.assert_allclose(with_moment[:, 1] - without[:, 1], cfg.disturbance.moment_n_m, rtol=1e-9)
