"""The results table's intervals against values worked by hand and their defining properties."""

from __future__ import annotations

import numpy as np
import pytest

from deploy.studies.results.stats import across_seeds, bootstrap_mean, wilson


@pytest.mark.parametrize(
    ("successes", "n", "low", "high"),
    [(8, 10, 0.4902, 0.9433), (0, 200, 0.0, 0.0188), (200, 200, 0.9812, 1.0), (35, 40, 0.7389, 0.9454)],
)
def test_wilson_matches_the_worked_values(successes: int, n: int, low: float, high: float) -> None:
    e = wilson(successes, n)
    assert e.value == successes / n
    assert (e.low, e.high) == (pytest.approx(low, abs=5e-5), pytest.approx(high, abs=5e-5))


@pytest.mark.parametrize(("successes", "n"), [(3, 2), (-1, 5), (0, 0)])
def test_wilson_refuses_impossible_counts(successes: int, n: int) -> None:
    with pytest.raises(ValueError):
        wilson(successes, n)


def test_bootstrap_brackets_the_mean_shrinks_with_n_and_repeats() -> None:
    rng = np.random.default_rng(1)
    small, large = rng.normal(10.0, 3.0, 20), rng.normal(10.0, 3.0, 2000)
    e = bootstrap_mean(small, seed=0)
    assert e.value == pytest.approx(small.mean())
    assert e.low < e.value < e.high
    wide, narrow = e.high - e.low, (lambda b: b.high - b.low)(bootstrap_mean(large, seed=0))
    assert narrow < wide / 5  # the width falls as 1 / sqrt(n): sqrt(100) = 10
    assert bootstrap_mean(small, seed=0) == e
    assert bootstrap_mean(small, seed=1) != e
    # the percentile interval is near mean +- 1.96 s.e. for normal data
    se = small.std(ddof=1) / np.sqrt(small.size)
    assert e.high - e.low == pytest.approx(2 * 1.96 * se, rel=0.15)


def test_bootstrap_of_constant_values_is_a_point_and_of_nothing_an_error() -> None:
    e = bootstrap_mean([2.5] * 7)
    assert (e.value, e.low, e.high) == (2.5, 2.5, 2.5)
    with pytest.raises(ValueError):
        bootstrap_mean([])


def test_across_seeds_is_mean_and_range_of_three_or_more() -> None:
    s = across_seeds([0.9, 0.7, 0.8])
    assert (s.mean, s.low, s.high, s.seeds) == (pytest.approx(0.8), 0.7, 0.9, 3)
    with pytest.raises(ValueError, match=">= 3 training seeds"):
        across_seeds([0.9, 0.8])
