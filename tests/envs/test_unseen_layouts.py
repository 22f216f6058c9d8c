"""The test-only layouts unlike the training generator's: what each kind is; training never draws one."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from envs.ship.config import ObstacleConfig
from envs.ship.geometry import point_segment_distance
from envs.ship.layouts import GENERATORS
from envs.ship.scenarios import unseen_layout_scenarios
from envs.ship.unseen_layouts import UNSEEN, bend, gap, narrow, stubs

N, CFG = 400, ObstacleConfig()


def _rng() -> np.random.Generator:
    return np.random.default_rng(11)


def test_training_can_never_draw_an_unseen_kind() -> None:
    assert not set(UNSEEN) & set(GENERATORS)
    for kind in UNSEEN:
        with pytest.raises(ValidationError):
            ObstacleConfig(layouts=(kind,))


def test_narrow_channels_are_narrower_than_any_training_channel() -> None:
    lay = narrow(N, _rng(), CFG)
    width = lay.segments[:, 1, 1] - lay.segments[:, 0, 1]
    assert width.min() >= 200 and width.max() <= 300  # training: 300-800 m
    assert np.all(np.abs(lay.start[:, 1]) <= 0.1 * width / 2)
    assert np.all(np.abs(lay.start[:, 2]) <= np.radians(5))


def test_a_bent_channel_keeps_its_width_through_the_bend() -> None:
    lay = bend(N, _rng(), CFG)
    seg = lay.segments
    for first, second in ((0, 1), (2, 3)):  # each wall: two legs that meet at the knee
        np.testing.assert_allclose(seg[:, first, 2:], seg[:, second, :2])
    d1, d2 = seg[:, 1, 2:] - seg[:, 1, :2], seg[:, 3, 2:] - seg[:, 3, :2]
    turn = np.degrees(np.abs(np.arctan2(d1[:, 1], d1[:, 0])))
    assert turn.min() >= 15 - 1e-9 and turn.max() <= 30 + 1e-9
    np.testing.assert_allclose(
        d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0], 0.0, atol=1e-6
    )  # parallel second legs
    half = seg[:, 2, 1]  # the first leg of the left wall lies at +half
    gap_after = point_segment_distance(seg[:, 1, 2], seg[:, 1, 3], seg[:, 3])  # end of one wall to the other
    np.testing.assert_allclose(gap_after, 2 * half, rtol=1e-9)


def test_jetties_leave_at_least_half_the_channel_and_alternate() -> None:
    lay = stubs(N, _rng(), CFG)
    half = lay.segments[:, 1, 1]
    jetty = lay.segments[:, 2:]
    reach = np.abs(jetty[..., 3] - jetty[..., 1])
    width = 2 * half[:, None]
    assert np.all(reach >= 0.25 * width - 1e-9) and np.all(reach <= 0.45 * width + 1e-9)
    assert np.all(np.sign(jetty[:, 0, 1]) == -np.sign(jetty[:, 1, 1]))  # from alternate walls
    assert np.all(np.diff(jetty[..., 0], axis=1) >= 600) and np.all(jetty[..., 0] <= 3500)


def test_a_breakwater_has_one_opening_near_the_course() -> None:
    lay = gap(N, _rng(), CFG)
    left, right = lay.segments[:, 0], lay.segments[:, 1]
    opening = right[:, 1] - left[:, 3]
    assert opening.min() >= 300 and opening.max() <= 500
    assert np.all(np.abs((right[:, 1] + left[:, 3]) / 2) <= 400)
    assert np.all((left[:, 0] >= 1200) & (left[:, 0] <= 2000))


def test_the_suite_is_seeded_starts_clear_and_inside_the_map() -> None:
    suite = unseen_layout_scenarios(200, 4)
    assert suite == unseen_layout_scenarios(200, 4) and suite != unseen_layout_scenarios(200, 5)
    assert {len(s.obstacles) for s in suite} == {2, 4, 5}  # narrow or gap, bend, stubs: every kind drawn
    for s in suite:
        seg = np.array(s.obstacles)
        assert point_segment_distance(np.array(s.start.x), np.array(s.start.y), seg).min() >= 90.0, s.name
        assert np.abs(seg).max() < 5000.0 and s.max_time_s == 600.0
