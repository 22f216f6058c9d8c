"""The sum tree against a plain cumulative sum: sizes, sums after updates, and the leaf each mass lands on."""

from __future__ import annotations

import numpy as np
import pytest

from distributed.sumtree import SumTree


def _tree(priorities: list[float], capacity: int | None = None) -> SumTree:
    tree = SumTree(capacity or len(priorities))
    tree.set(np.arange(len(priorities)), np.array(priorities, float))
    return tree


def _leaf_by_cumsum(priorities: list[float], mass: float) -> int:
    """The first leaf whose cumulative priority exceeds ``mass`` (the reference for ``find``)."""
    return int(np.searchsorted(np.cumsum(priorities), mass, side="right"))


@pytest.mark.parametrize(("capacity", "size"), [(1, 1), (2, 2), (3, 4), (5, 8), (8, 8), (9, 16)])
def test_the_leaf_row_is_the_next_power_of_two(capacity, size):
    tree = SumTree(capacity)
    assert tree.size == size
    assert tree.nodes.shape == (2 * size,) and not tree.nodes.any()
    assert tree.total == 0.0


@pytest.mark.parametrize("capacity", [1, 2, 3, 5, 8])
def test_every_node_is_the_sum_of_its_leaves_after_updates(capacity):
    rng = np.random.default_rng(capacity)
    tree, want = SumTree(capacity), np.zeros(capacity)
    for _ in range(20):
        leaves = rng.integers(0, capacity, rng.integers(1, 4))
        prio = rng.random(len(leaves))
        tree.set(leaves, prio)
        want[leaves] = prio  # numpy's fancy assignment: a repeated leaf keeps its last value
        assert tree.total == pytest.approx(want.sum(), rel=1e-12)
        np.testing.assert_array_equal(tree.get(np.arange(capacity)), want)
    for node in range(1, tree.size):  # each internal node: the sum of its subtree's leaves
        lo, hi = node, node + 1
        while lo < tree.size:
            lo, hi = 2 * lo, 2 * hi
        assert tree.nodes[node] == pytest.approx(tree.nodes[lo:hi].sum(), rel=1e-12)


def test_a_repeated_leaf_keeps_its_last_priority():
    tree = SumTree(4)
    tree.set(np.array([2, 2, 2]), np.array([5.0, 1.0, 3.0]))
    assert tree.total == 3.0 and tree.get(np.array([2]))[0] == 3.0


def test_find_lands_where_the_cumulative_sum_does():
    prio = [1.0, 2.0, 0.0, 3.0, 4.0]
    tree = _tree(prio, capacity=6)
    masses = np.array([0.0, 0.5, 1.0, 2.9, 3.0, 5.99, 6.0, 9.5, 9.999])
    want = [_leaf_by_cumsum(prio, m) for m in masses]
    assert tree.find(masses).tolist() == want == [0, 0, 1, 1, 3, 3, 4, 4, 4]


def test_a_mass_on_a_boundary_belongs_to_the_right_and_zero_leaves_are_never_found():
    tree = _tree([0.0, 1.0, 1.0, 0.0])
    assert tree.find(np.array([0.0, 1.0, 1.5])).tolist() == [1, 2, 2]


def test_find_on_a_one_leaf_tree_returns_that_leaf():
    assert _tree([2.0]).find(np.array([0.0, 1.9])).tolist() == [0, 0]


def test_find_takes_a_single_mass():
    assert _tree([1.0, 2.0, 3.0]).find(np.array([3.5])).tolist() == [2]
