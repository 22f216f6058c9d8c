"""Rays, segment distances, hull clearance and the generated dock layouts."""

from __future__ import annotations

import numpy as np
import pytest

from envs.ship.config import ObstacleConfig
from envs.ship.container import B, L
from envs.ship.geometry import body_to_world, hull_clearance, hull_outline, ray_distances, segment_distance
from envs.ship.layouts import GENERATORS, generate

WALL_EAST = np.array([[[-1000.0, 300.0, 1000.0, 300.0]]])  # a north-south wall 300 m east of the origin


def test_body_to_world_rotates_bow_with_heading() -> None:
    pts = body_to_world(np.array([[10.0, 20.0]]), np.array([np.pi / 2]), np.array([[87.5, 0.0], [0.0, 12.7]]))
    np.testing.assert_allclose(pts[0], [[10.0, 107.5], [-2.7, 20.0]], atol=1e-12)


@pytest.mark.parametrize(
    ("angle", "expected"),
    [(np.pi / 2, 300.0), (np.pi / 4, 300.0 * np.sqrt(2)), (-np.pi / 2, 500.0), (0.0, 500.0), (0.1, 500.0)],
)
def test_ray_distance_to_wall(angle: float, expected: float) -> None:
    # east hits at 300 m, the diagonal at 424 m; west, parallel, and 0.1 rad (which would meet the wall's
    # line 2990 m north, past its end) see nothing within range.
    got = ray_distances(np.zeros((1, 1, 2)), np.array([[angle]]), WALL_EAST, np.ones((1, 1), bool), 500.0)
    assert got[0, 0] == pytest.approx(expected)


def test_ray_ignores_masked_segments_and_picks_nearest() -> None:
    segs = np.array([[[-1000.0, 300.0, 1000.0, 300.0], [-1000.0, 100.0, 1000.0, 100.0]]])
    origin, angle = np.zeros((1, 1, 2)), np.array([[np.pi / 2]])
    assert ray_distances(origin, angle, segs, np.array([[True, True]]), 500.0)[0, 0] == pytest.approx(100.0)
    assert ray_distances(origin, angle, segs, np.array([[True, False]]), 500.0)[0, 0] == pytest.approx(300.0)


@pytest.mark.parametrize(
    ("a", "b", "expected"),
    [
        ([0, 0, 10, 0], [5, -5, 5, 5], 0.0),  # crossing
        ([0, 0, 10, 0], [0, 3, 10, 3], 3.0),  # parallel
        ([0, 0, 10, 0], [13, 4, 20, 4], 5.0),  # end point to end point (3-4-5)
        ([0, 0, 10, 0], [5, 2, 5, 9], 2.0),  # T without touching
    ],
)
def test_segment_distance(a: list[float], b: list[float], expected: float) -> None:
    assert segment_distance(np.array(a, float), np.array(b, float)) == pytest.approx(expected)
    assert segment_distance(np.array(b, float), np.array(a, float)) == pytest.approx(expected)


def test_hull_clearance_depends_on_heading() -> None:
    outline = hull_outline(L, B)
    pos, valid = np.zeros((2, 2)), np.ones((2, 1), bool)
    got = hull_clearance(pos, np.array([0.0, np.pi / 2]), outline, np.repeat(WALL_EAST, 2, 0), valid)
    np.testing.assert_allclose(got, [300.0 - B / 2, 300.0 - L / 2])
    none = hull_clearance(pos[:1], np.zeros(1), outline, np.zeros((1, 0, 4)), np.zeros((1, 0), bool))
    assert np.isinf(none[0])


@pytest.mark.parametrize("kind", sorted(GENERATORS))
def test_layouts_start_clear_of_docks_inside_the_map(kind: str) -> None:
    cfg = ObstacleConfig(layouts=(kind,))
    lay = generate(256, np.random.default_rng(1), cfg)
    assert lay.valid.any(axis=1).all()
    clearance = hull_clearance(lay.start[:, :2], lay.start[:, 2], hull_outline(L, B), lay.segments, lay.valid)
    assert clearance.min() > 50.0
    assert np.abs(lay.segments[lay.valid]).max() < 5000.0
    assert np.abs(lay.target).max() < 5000.0
    assert np.ptp(lay.start[:, 2]) > np.pi  # start heading varies with the random rotation


def test_pier_target_lies_between_two_piers() -> None:
    lay = generate(64, np.random.default_rng(2), ObstacleConfig(layouts=("piers",)))
    for segs, valid, target in zip(lay.segments, lay.valid, lay.target, strict=True):
        d = segment_distance(np.array([*target, *target]), segs[valid])
        assert d.min() >= 250.0 / 2 - 1e-6  # half the smallest slot width
