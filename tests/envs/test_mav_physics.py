"""Spec §2.9 sanity checks and the string/quaternion invariants, on the bare batched physics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from envs.mav import quat
from envs.mav.config import MavConfig
from envs.mav.params import MavParams
from envs.mav.physics import MavPhysics, MavState
from envs.mav.ppm import PpmCast

CFG = MavConfig(randomisation={"enabled": False})
G = CFG.gravity_m_s2
ANCHOR = np.asarray(CFG.room.anchor_m)


def make(n: int = 1, cfg: MavConfig = CFG) -> MavPhysics:
    """Nominal physics for n MAVs, level, 1.5 m below the anchor (string slack), motors off."""
    state = MavState.zeros(n)
    state.p[:] = (ANCHOR - np.array([0.0, 0.0, 1.5]))[:, None]
    return MavPhysics(cfg, MavParams.nominal(cfg, n), state)


def targets_for_ppm(ph: MavPhysics, ppm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Actuator targets for channel values ``ppm`` (n, 4), motors set to their steady state."""
    cast = PpmCast(CFG.action, CFG.control_hz)
    act = cast.actuators_us(ppm)
    f_ss, delta_cmd = ph.targets(cast.motor_fraction(act), cast.servo_fraction(act))
    ph.state.f[:] = f_ss
    ph.state.delta[:] = delta_cmd
    return f_ss, delta_cmd


def hover_frequency() -> float:
    a = CFG.airframe
    return (a.mass_kg * G / 2 - a.c2_n) / a.c1_n_per_hz


def run(ph: MavPhysics, f_ss: np.ndarray, delta_cmd: np.ndarray, seconds: float) -> None:
    for _ in range(round(seconds / CFG.substep_s)):
        ph.substep(f_ss, delta_cmd)


def test_hover_trim_near_1690us() -> None:
    ph = make()
    ph.substep(*targets_for_ppm(ph, np.array([[1690.0, 1690.0, 1500.0, 1500.0]])))
    assert abs(ph.acc[2, 0]) < 0.05 * G
    ph = make()
    ph.substep(*targets_for_ppm(ph, np.array([[1600.0, 1600.0, 1500.0, 1500.0]])))
    assert ph.acc[2, 0] < -0.05 * G  # well below trim it sinks: the check above can fail


def _state_vector(s: MavState) -> np.ndarray:
    return np.concatenate([s.p, s.v, quat.to_rotation_vector(s.q), s.w])


def test_unstable_hover_mode_doubles_in_about_035s() -> None:
    """Finite-difference linearisation at hover: the longitudinal (u, pitch) pair is unstable, doubling
    time ~0.35 s (spec: 1.98 +- 4.85j); a simulated small tilt grows accordingly."""
    eps, n = 1e-6, 13
    ph = make(n)
    f0 = np.full((2, n), hover_frequency())
    ph.state.f[:] = f0
    zero = np.zeros((2, n))
    for j in range(12):
        if j < 6:
            (ph.state.p if j < 3 else ph.state.v)[j % 3, j + 1] += eps
        elif j < 9:
            ph.state.q[:, j + 1] = quat.multiply(
                ph.state.q[:, j + 1 : j + 2], quat.from_rotation_vector(np.eye(3)[:, j - 6 : j - 5] * eps)
            )[:, 0]
        else:
            ph.state.w[j - 9, j + 1] += eps
    x0 = _state_vector(ph.state)
    ph.substep(f0, zero)
    x1 = _state_vector(ph.state)
    jac = ((x1[:, 1:] - x0[:, 1:]) - (x1[:, :1] - x0[:, :1])) / (eps * CFG.substep_s)
    longitudinal = [3, 7, 10]  # v_x, pitch angle, pitch rate
    eig = np.linalg.eigvals(jac[np.ix_(longitudinal, longitudinal)])
    unstable = eig[eig.real > 0]
    assert len(unstable) == 2 and abs(unstable[0].imag) > 1.0  # an oscillatory pair
    doubling = math.log(2) / unstable[0].real
    assert 0.30 < doubling < 0.40, eig

    ph = make()
    ph.state.f[:] = hover_frequency()
    ph.state.q[:, 0] = quat.from_rotation_vector(np.array([[0.0], [1e-3], [0.0]]))[:, 0]
    run(ph, ph.state.f.copy(), np.zeros((2, 1)), 2.0)
    pitch = abs(quat.to_rotation_vector(ph.state.q)[1, 0])
    assert 1e-3 * 2 ** (2.0 / 0.5) < pitch + 0.05 * abs(ph.state.w[1, 0])  # grew much more than 2x/0.5 s


def test_yaw_rate_decays_at_about_20_per_s() -> None:
    ph = make()
    ph.state.f[:] = hover_frequency()
    ph.state.w[2] = 1.0
    run(ph, ph.state.f.copy(), np.zeros((2, 1)), 0.05)
    rate = -math.log(ph.state.w[2, 0]) / 0.05
    a = CFG.airframe
    expected = 2 * a.beta_n_s_per_m_hz[0] * hover_frequency() * a.l_y_m**2 / a.inertia_kg_m2[2]
    assert rate == pytest.approx(expected, rel=0.05)
    assert 15.0 < rate < 25.0


def hanging(n: int = 1, offset_x: float = 0.0) -> MavPhysics:
    """Motors off, hanging at rest on the taut string (static stretch m g / k), offset along x."""
    ph = make(n)
    s = CFG.string
    radius = s.length_m + CFG.airframe.mass_kg * G / s.stiffness_n_per_m
    drop = math.sqrt(radius**2 - offset_x**2) + s.attach_height_m
    ph.state.p[:] = (ANCHOR + np.array([offset_x, 0.0, -drop]))[:, None]
    return ph


def test_hanging_at_rest_tension_is_weight_and_stretch_is_mm() -> None:
    ph = hanging()
    zero = np.zeros((2, 1))
    tensions, stretch = [], []
    for _ in range(500):
        ph.substep(zero, zero)
        tensions.append(ph.tension[0])
        stretch.append(ph.distance_to_anchor()[0] - CFG.string.length_m)
    assert np.mean(tensions) == pytest.approx(CFG.airframe.mass_kg * G, rel=0.01)
    assert 0.0 < max(stretch) < 0.003
    assert np.linalg.norm(ph.state.v) < 1e-3


def test_taut_pendulum_period() -> None:
    ph = hanging(offset_x=0.1)
    zero = np.zeros((2, 1))
    x, crossings = [], []
    for k in range(round(7.5 / CFG.substep_s)):
        ph.substep(zero, zero)
        x.append(ph.state.p[0, 0] - ANCHOR[0])
        if k and x[-2] > 0 >= x[-1]:
            crossings.append(k * CFG.substep_s)
    period = np.diff(crossings).mean()
    assert period == pytest.approx(2 * math.pi * math.sqrt(CFG.string.length_m / G), rel=0.03)


def test_free_fall_to_taut_string_in_077s() -> None:
    cfg = MavConfig(randomisation={"enabled": False}, airframe={"drag_area_m2": 0.0})
    ph = make(1, cfg)
    ph.state.p[:] = (ANCHOR - np.array([0.0, 0.0, cfg.string.attach_height_m + 1e-3]))[:, None]
    zero = np.zeros((2, 1))
    t, peak = 0.0, 0.0
    while ph.tension[0] == 0.0:
        ph.substep(zero, zero)
        t += cfg.substep_s
    for _ in range(100):
        ph.substep(zero, zero)
        peak = max(peak, ph.tension[0])
    assert t == pytest.approx(math.sqrt(2 * cfg.string.length_m / G), abs=0.02)
    assert peak > 10 * cfg.airframe.mass_kg * G  # the catch is a hard jerk: log it, never hide it


def test_mirrored_action_mirrors_roll_and_yaw() -> None:
    ph = make(2)
    ppm = np.array([[1750.0, 1650.0, 1600.0, 1450.0], [1650.0, 1750.0, 1450.0, 1600.0]])
    f_ss, delta_cmd = targets_for_ppm(ph, ppm)
    run(ph, f_ss, delta_cmd, 0.6)
    s = ph.state
    assert abs(s.w[0, 0]) > 0.1 and abs(s.w[2, 0]) > 0.1  # the inputs really roll and yaw it
    np.testing.assert_allclose(s.p[[0, 2], 0], s.p[[0, 2], 1], rtol=1e-9)
    np.testing.assert_allclose(s.p[1, 0] - ANCHOR[1], -(s.p[1, 1] - ANCHOR[1]), atol=1e-12)
    np.testing.assert_allclose(s.w[[0, 2], 0], -s.w[[0, 2], 1], rtol=1e-9)
    np.testing.assert_allclose(s.w[1, 0], s.w[1, 1], rtol=1e-9)


def test_quaternion_stays_unit_and_true_acc_is_dv_dt() -> None:
    ph = make(8)
    rng = np.random.default_rng(0)
    ph.state.w[:] = rng.uniform(-5, 5, (3, 8))
    f_ss = rng.uniform(10, 24, (2, 8))
    delta_cmd = rng.uniform(-0.3, 0.3, (2, 8))
    for _ in range(500):
        v0 = ph.state.v.copy()
        ph.substep(f_ss, delta_cmd)
        np.testing.assert_allclose((ph.state.v - v0) / CFG.substep_s, ph.acc, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(ph.state.q, axis=0), 1.0, atol=1e-12)


def test_torque_free_tumble_keeps_its_angular_momentum() -> None:
    """Motors off, string slack, no body drag: a fast spin near the major axis keeps its momentum."""
    ph = make(1, MavConfig(randomisation={"enabled": False}, airframe={"rot_damping_n_m_s": (0.0, 0.0, 0.0)}))
    ph.state.w[:, 0] = [70.0, 20.0, -25.0]
    inertia = ph.params.inertia[:, 0]
    h0 = np.linalg.norm(inertia * ph.state.w[:, 0])
    zero = np.zeros((2, 1))
    run(ph, zero, zero, 0.3)  # falls 0.44 m: the string stays slack
    assert np.linalg.norm(inertia * ph.state.w[:, 0]) == pytest.approx(h0, rel=0.002)
