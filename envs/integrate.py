"""Fixed-step integrators for batched ODEs ``xdot = f(x, u)`` (x: ``(N, n)``), shared by ship and MAV."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Dynamics = Callable[[Array, Array], Array]


def euler(f: Dynamics, x: Array, u: Array, h: float) -> Array:
    """One forward-Euler step: ``x + h f(x, u)``."""
    return x + h * f(x, u)


def rk4(f: Dynamics, x: Array, u: Array, h: float) -> Array:
    """One classical Runge-Kutta step with ``u`` held constant over the step (as MSS ``rk4.m``)."""
    k1 = f(x, u)
    k2 = f(x + 0.5 * h * k1, u)
    k3 = f(x + 0.5 * h * k2, u)
    k4 = f(x + h * k3, u)
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


INTEGRATORS: dict[str, Callable[[Dynamics, Array, Array, float], Array]] = {"euler": euler, "rk4": rk4}
