"""The intervals of the results table: Wilson for rates, a percentile bootstrap for means, and the
summary across training seeds."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

Z95 = 1.959963984540054  # the standard normal's 97.5 % quantile


@dataclass(frozen=True)
class Estimate:
    """A point estimate with its 95 % interval."""

    value: float
    low: float
    high: float


@dataclass(frozen=True)
class SeedSummary:
    """A figure across training seeds: their mean and range (rliable style), and how many there were."""

    mean: float
    low: float
    high: float
    seeds: int


def wilson(successes: int, n: int, z: float = Z95) -> Estimate:
    """The rate ``successes / n`` with its Wilson score interval."""
    if n <= 0 or not 0 <= successes <= n:
        raise ValueError(f"need 0 <= successes <= n and n > 0, got {successes}/{n}")
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return Estimate(p, max(0.0, centre - half), min(1.0, centre + half))


def bootstrap_mean(values: Sequence[float], *, seed: int = 0, resamples: int = 10_000) -> Estimate:
    """The mean of ``values`` with its percentile bootstrap 95 % interval (a fixed ``seed``: the same
    values give the same interval)."""
    x = np.asarray(values, float)
    if x.size == 0:
        raise ValueError("the mean of no values")
    rng = np.random.default_rng(seed)
    means = x[rng.integers(0, x.size, (resamples, x.size))].mean(axis=1)
    low, high = np.percentile(means, [2.5, 97.5])
    return Estimate(float(x.mean()), float(low), float(high))


def across_seeds(values: Sequence[float]) -> SeedSummary:
    """The mean and range of one figure over three or more training seeds: a headline needs them."""
    if len(values) < 3:
        raise ValueError(f"a headline needs >= 3 training seeds, got {len(values)}")
    x = np.asarray(values, float)
    return SeedSummary(float(x.mean()), float(x.min()), float(x.max()), len(values))
