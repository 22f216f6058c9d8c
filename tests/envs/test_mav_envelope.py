"""The action envelope, shared by the sim's PPM cast and the rig's safety layer."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from envs.mav.envelope import ActionEnvelope

ENVELOPE = ActionEnvelope()
IDLE = np.array([1100.0, 1100.0, 1500.0, 1500.0])
POSITIVE = "^max_step_us and max_rate_us_per_s must be positive$"


@pytest.mark.parametrize(
    ("dt", "step"), [(0.2, 200.0), (0.1, 100.0), (0.05, 50.0), (0.02, 20.0), (1.0, 200.0)]
)
def test_the_slew_is_a_rate_capped_per_command(dt: float, step: float) -> None:
    assert ENVELOPE.step_us(dt) == pytest.approx(step)


@pytest.mark.parametrize("dt", [0.0, -0.1])
def test_no_time_no_motion(dt: float) -> None:
    assert ENVELOPE.step_us(dt) == 0.0
    out = ENVELOPE.limit(IDLE, np.zeros(4), IDLE + 300.0, dt)
    np.testing.assert_array_equal(out, IDLE)


def test_range_and_slew_per_channel() -> None:
    prev = np.array([1150.0, 1850.0, 1500.0, 1500.0])
    out = ENVELOPE.limit(prev, np.zeros(4), np.array([900.0, 2500.0, 1700.0, 1370.0]), 0.1)
    np.testing.assert_array_equal(out, [1100.0, 1900.0, 1600.0, 1400.0])  # floor, ceiling, +100, -100


def test_a_motor_holds_one_command_before_it_reverses_a_servo_need_not() -> None:
    prev, rising = np.array([1500.0, 1500.0, 1500.0, 1500.0]), np.array([200.0, -200.0, 200.0, -200.0])
    out = ENVELOPE.limit(prev, rising, np.array([1300.0, 1700.0, 1300.0, 1700.0]), 0.2)
    np.testing.assert_array_equal(out, [1500.0, 1500.0, 1300.0, 1700.0])  # motors hold, servos reverse
    held = ENVELOPE.limit(out, out - prev, np.array([1300.0, 1700.0, 1300.0, 1700.0]), 0.2)
    np.testing.assert_array_equal(held, [1300.0, 1700.0, 1300.0, 1700.0])  # after the hold, they may


def test_a_motor_that_moved_one_microsecond_still_holds_before_reversing() -> None:
    prev = np.full(4, 1500.0)
    out = ENVELOPE.limit(
        prev, np.array([1.0, -1.0, 0.0, 0.0]), np.array([1300.0, 1700.0, 1300.0, 1700.0]), 0.2
    )
    np.testing.assert_array_equal(out, [1500.0, 1500.0, 1300.0, 1700.0])


def test_the_motor_channels_are_configurable() -> None:
    env = ActionEnvelope(motor_channels=(2,))
    out = env.limit(np.full(4, 1500.0), np.full(4, 100.0), np.full(4, 1400.0), 0.2)
    np.testing.assert_array_equal(out, [1400.0, 1400.0, 1500.0, 1400.0])


def test_steps_are_whole_microseconds_truncated_toward_the_last_value() -> None:
    prev = np.array([1300.0, 1300.0, 1500.0, 1500.0])
    out = ENVELOPE.limit(prev, np.zeros(4), prev + np.array([10.9, -10.9, 0.4, -0.6]), 0.2)
    np.testing.assert_array_equal(out, prev + np.array([10.0, -10.0, 0.0, 0.0]))
    at_15_hz = ENVELOPE.limit(prev, np.zeros(4), prev + 500.0, 1.0 / 15.0)  # 66.67 us allowed
    np.testing.assert_array_equal(at_15_hz, prev + 66.0)


def test_it_works_on_batches() -> None:
    prev = np.tile(IDLE, (3, 1))
    delta = np.array([[0.0] * 4, [-1.0, 0, 0, 0], [5.0, 0, 0, 0]])
    out = ENVELOPE.limit(prev, delta, prev + 150.0, 0.2)
    assert out.shape == (3, 4)
    np.testing.assert_array_equal(out[:, 0], [1250.0, 1100.0, 1250.0])  # row 1 falling: holds first


@pytest.mark.parametrize(
    ("bad", "why"),
    [
        ({"ppm_min_us": 1900, "ppm_max_us": 1100}, "ppm_min_us 1900 must be below ppm_max_us 1100"),
        ({"ppm_min_us": 1500, "ppm_max_us": 1500}, "ppm_min_us 1500 must be below ppm_max_us 1500"),
        ({"max_step_us": 0.0}, POSITIVE),
        ({"max_rate_us_per_s": -1.0}, POSITIVE),
        ({"max_rate_us_per_s": 0.0}, POSITIVE),
        ({"motor_channels": (4,)}, r"motor_channels \(4,\) must name channels 0..3"),
        ({"motor_channels": (0, -1)}, r"motor_channels \(0, -1\) must name channels 0..3"),
    ],
)
def test_a_bad_envelope_is_refused(bad: dict, why: str) -> None:
    with pytest.raises(ValueError, match=why):
        ActionEnvelope(**bad)


def test_an_envelope_at_its_bounds_is_accepted() -> None:
    tight = ActionEnvelope(
        ppm_min_us=1499, ppm_max_us=1500, max_step_us=0.5, max_rate_us_per_s=0.5, motor_channels=(0, 3)
    )
    assert tight.step_us(0.5) == 0.25 and tight.step_us(2.0) == 0.5


targets = st.lists(st.lists(st.floats(-3000, 5000), min_size=4, max_size=4), min_size=1, max_size=40)


@settings(max_examples=200, deadline=None)
@given(targets, st.floats(0.0, 0.5))
def test_no_target_sequence_leaves_the_envelope(seq: list, dt: float) -> None:
    prev, delta = IDLE.copy(), np.zeros(4)
    for target in seq:
        new = ENVELOPE.limit(prev, delta, np.asarray(target), dt)
        step = new - prev
        assert np.all((new >= 1100) & (new <= 1900)) and np.all(new == np.rint(new))
        assert np.all(np.abs(step) <= ENVELOPE.step_us(dt))
        assert np.all(step[:2] * delta[:2] >= 0.0)  # a motor never reverses without a zero step between
        prev, delta = new, step
