"""Auto-reset's stillness test: judged from poses, so mocap noise on the differenced rates can't block it."""

from __future__ import annotations

import numpy as np
import pytest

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


def _pose(z: float = 1.5, yaw: float = 0.0) -> np.ndarray:
    """A 19-value state at ``(0, 0, z)``, yawed by ``yaw`` rad, rates zero."""
    s = np.zeros(19)
    s[2], s[5], s[6] = z, np.sin(yaw / 2), np.cos(yaw / 2)
    return s


def _detector(times, poses, **kwargs) -> StillnessDetector:
    det = StillnessDetector(**kwargs)
    for t, pose in zip(times, poses, strict=True):
        det.add(t, pose)
    return det


@pytest.mark.parametrize(
    ("offset", "yaw", "still"),
    [(0.0195, 0.0, True), (0.0205, 0.0, False), (0.0, 0.049, True), (0.0, 0.051, False)],
)
def test_the_defaults_are_2_cm_and_0_05_rad_over_a_second(offset: float, yaw: float, still: bool) -> None:
    times = np.arange(10) * 0.1  # 0.9 s: nine tenths of the window
    poses = [_pose(1.5 + offset * (-1) ** k, yaw * (k % 2)) for k in range(10)]  # +-offset about 1.5 m
    assert _detector(times, poses).still() is still
    assert not _detector(times[:-1], poses[:-1]).still()  # 0.8 s is not yet a window


@pytest.mark.parametrize(("span", "still"), [(0.875, False), (0.9, True)])
def test_nine_tenths_of_the_window_is_enough(span: float, still: bool) -> None:
    start = 100.0  # a clock well past zero: the span is measured from the window's first pose
    assert _detector([start, start + span / 2, start + span], [_pose()] * 3).still() is still


def test_two_poses_a_window_apart_are_still_one_pose_never_is() -> None:
    assert _detector([0.0, 1.0], [_pose()] * 2).still()
    assert not _detector([0.0], [_pose()], window_s=0.0).still()
    assert _detector([0.0, 0.0], [_pose()] * 2, window_s=0.0).still()


def test_a_pose_a_window_old_stays_in_it_and_drops_out_just_after() -> None:
    det = _detector([0.0], [_pose(1.0)], window_s=1.0)  # 0.5 m off: spoils any window it is in
    for k in range(1, 9):
        det.add(k * 0.125, _pose())
    assert not det.still()  # t = 1.0: the first pose is exactly one window old, still counted
    det.add(1.125, _pose())
    assert det.still()


def test_the_thresholds_are_inclusive() -> None:
    assert (
        _detector([0.0, 0.5, 1.0], [_pose(1.0), _pose(1.5), _pose(1.0)], max_offset_m=0.25).still() is False
    )
    assert _detector([0.0, 1.0], [_pose(1.0), _pose(1.5)], max_offset_m=0.25).still()  # mean 1.25: 0.25 off
    assert _detector([0.0, 1.0], [_pose()] * 2, max_offset_m=0.0, max_angle_rad=0.0).still()


def test_the_attitude_is_judged_against_the_latest_pose() -> None:
    times = [0.0, 0.5, 1.0]
    assert _detector(times, [_pose(yaw=0.0), _pose(yaw=0.08), _pose(yaw=0.04)]).still()  # 0.04 rad each way
    assert not _detector(times, [_pose(yaw=0.0), _pose(yaw=0.04), _pose(yaw=0.08)]).still()


def test_a_quaternion_and_its_negation_are_one_attitude() -> None:
    flipped = _pose()
    flipped[3:7] *= -1.0
    assert _detector([0.0, 1.0], [_pose(), flipped]).still()
    near_unit = _pose()
    near_unit[3:7] = [0.01, 0.01, 0.0, 0.9998999949995]
    assert near_unit[3:7] @ near_unit[3:7] > 1.0  # rounding: the dot must be clipped before arccos
    assert _detector([0.0, 1.0], [near_unit] * 2).still()


def test_a_non_finite_rate_restarts_the_window_too() -> None:
    det = _detector([0.0, 1.0], [_pose()] * 2)
    bad = _pose()
    bad[12] = np.inf
    det.add(1.1, bad)
    assert not det.still()
    det.add(1.2, _pose())
    det.reset()
    det.add(2.2, _pose())
    assert not det.still()


def test_a_reused_state_buffer_does_not_rewrite_the_window() -> None:
    det, buf = StillnessDetector(), _pose()
    for k in range(11):
        buf[2] = 1.0 + 0.1 * k  # the caller moves 10 cm a sample and reuses its array
        det.add(0.1 * k, buf)
    assert not det.still()
