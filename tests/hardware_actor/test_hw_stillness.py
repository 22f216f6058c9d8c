"""Auto-reset's stillness test: judged from poses, so mocap noise on the differenced rates can't block it."""

from __future__ import annotations

import numpy as np

from hardware_actor.stillness import StillnessDetector

QUAT_LEVEL = np.array([0.0, 0.0, 0.0, 1.0])


def _state(pos, quat, rng):
    """A 19-value state whose rates are pure noise, as differencing noisy 100 Hz poses gives."""
    s = np.zeros(19)
    s[0:3], s[3:7] = pos, quat
    s[7:19] = rng.normal(0.0, 0.5, 12)  # ~0.5 m/s and rad/s of differencing noise
    return s


def _feed(det, poses, rng, dt=0.2):
    for k, (pos, quat) in enumerate(poses):
        det.add(k * dt, _state(pos, quat, rng))


def test_still_despite_noisy_rates():
    rng = np.random.default_rng(0)
    det = StillnessDetector()
    _feed(det, [(rng.normal([0, 0, 1.5], 0.002), QUAT_LEVEL) for _ in range(6)], rng)
    assert det.still()


def test_a_swinging_or_turning_mav_is_not_still():
    rng = np.random.default_rng(1)
    swing = StillnessDetector()
    _feed(swing, [([0.1 * np.sin(2.0 * k * 0.2), 0, 1.5], QUAT_LEVEL) for k in range(6)], rng)
    assert not swing.still()
    turn = StillnessDetector()
    yaw = [np.array([0, 0, np.sin(a / 2), np.cos(a / 2)]) for a in np.linspace(0, 0.3, 6)]
    _feed(turn, [([0, 0, 1.5], q) for q in yaw], rng)
    assert not turn.still()


def test_needs_a_full_window_and_restarts_on_bad_frames():
    rng = np.random.default_rng(2)
    det = StillnessDetector(window_s=1.0)
    _feed(det, [([0, 0, 1.5], QUAT_LEVEL)] * 3, rng)  # 0.4 s of data
    assert not det.still()
    _feed(det, [([0, 0, 1.5], QUAT_LEVEL)] * 6, rng)
    assert det.still()
    det.add(2.0, np.full(19, np.nan))
    assert not det.still()
