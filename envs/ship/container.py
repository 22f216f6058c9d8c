"""Son & Nomoto (1982) 4-DOF high-speed container ship: a batched port of MSS ``container.m``.

The port follows the executable code of ``container.m`` since the 2022-07-27 bug fix (``uP = u*(...)``),
in the same operation order. State ``x = [u v r x y psi p phi delta n]`` (m/s, m/s, rad/s, m, m, rad,
rad/s, rad, rad, rpm), input ``ui = [delta_c, n_c]`` (rad, rpm). Constants and equations are documented
in ``container_ship.md`` (sections 2 and 3); the names below are the ones used there. The state's
named indices are in :mod:`envs.ship.state_layout`.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import NDArray

from envs.integrate import INTEGRATORS
from envs.ship.state_layout import STATE_DIM

Array = NDArray[np.float64]

L = 175.0  # length between perpendiculars (m)
B = 25.40  # beam (m), not used by the model, used for the hull outline of the tasks
DELTA_MAX = 10.0 * np.pi / 180.0  # rudder command saturation (rad)
DDELTA_MAX = 5.0 * np.pi / 180.0  # rudder rate saturation (rad/s)
N_MAX_RPM = 160.0  # shaft command saturation (rpm)
H = 0.1  # MSS demo step (s)

_G, _NABLA, _AR, _ASPECT, _D, _GM, _T_DED = 9.81, 21222.0, 33.0376, 1.8219, 6.533, 0.3 / L, 0.175
_M, _MX, _MY = 0.00792, 0.000238, 0.007049
_IX, _ALPHAY, _LX, _LY, _IZ, _JX, _JZ = 0.0000176, 0.05, 0.0313, 0.0313, 0.000456, 0.0000034, 0.000419
_XUU, _XVR, _XRR, _XPHIPHI, _XVV = -0.0004226, -0.00311, 0.00020, -0.00020, -0.00386
_K = (0.0003026, -0.000063, -0.0000075, -0.000021, 0.002843, -0.0000462, -0.000588, 0.0010565,
      -0.0012012, -0.0000793, -0.000243, 0.00003569)  # fmt: skip
_Y = (-0.0116, 0.00242, 0.0, -0.000063, -0.109, 0.00177, 0.0214, -0.0405,
      0.04605, 0.00304, 0.009325, -0.001368)  # fmt: skip
_N = (-0.0038545, -0.00222, 0.000213, -0.0001424, 0.001492, -0.00229, -0.0424, 0.00156,
      -0.019058, -0.0053766, -0.0038592, 0.0024195)  # fmt: skip
_KK, _EPS, _XR, _WP, _TAU, _XP, _CPV, _CPR, _GA = 0.631, 0.921, -0.5, 0.184, 1.09, -0.526, 0.0, 0.0, 0.088
_CRR, _CRRRR, _CRRRV, _CRX, _AH, _ZR, _XH = -0.156, -0.275, 1.96, 0.71, 0.237, 0.033, -0.48

_M11 = _M + _MX
_M22 = _M + _MY
_M32 = -_MY * _LY
_M42 = _MY * _ALPHAY
_M33 = _IX + _JX
_M44 = _IZ + _JZ
_DETM = _M22 * _M33 * _M44 - _M32**2 * _M44 - _M42**2 * _M33
_YKN = np.array([_Y, _K, _N])
_FN_COEF = -((6.13 * _ASPECT) / (_ASPECT + 2.25)) * (_AR / L**2)


def _basis(v: Array, r: Array, p: Array, phi: Array) -> Array:
    """The 12 monomials shared by the sway, roll and yaw polynomials of ``container.m``, ``(12, N)``."""
    v2, r2, phi2 = v * v, r * r, phi * phi
    return np.stack([v, r, p, phi, v2 * v, r2 * r, v2 * r, v * r2, v2 * phi, v * phi2, r2 * phi, r * phi2])


def _check(x: Array, ui: Array) -> tuple[Array, Array]:
    """Return ``x`` and ``ui`` as ``(N, 10)`` and ``(N, 2)`` float arrays, or raise ``ValueError``."""
    x2 = np.atleast_2d(np.asarray(x, dtype=np.float64))
    u2 = np.atleast_2d(np.asarray(ui, dtype=np.float64))
    if x2.ndim != 2 or x2.shape[1] != STATE_DIM:
        raise ValueError(f"x must have shape (10,) or (N, 10), got {np.shape(x)}")
    if u2.shape != (x2.shape[0], 2):
        raise ValueError(f"ui must have shape (2,) or ({x2.shape[0]}, 2), got {np.shape(ui)}")
    return x2, u2


def _require_positive(value: Array, message: str, name: str, unit: str) -> None:
    """Raise ``ValueError(message)`` naming the first value <= 0 (and its ship when batched)."""
    bad = ~(value > 0)
    if bad.any():
        i = int(np.argmax(bad))
        where = f" for ship {i}" if value.size > 1 else ""
        raise ValueError(f"{message} ({name} = {float(value[i])!r} {unit}{where})")


def container(x: Array, ui: Array) -> tuple[Array, Array]:
    """Return ``(xdot, U)`` of MSS ``container.m`` for one state ``(10,)`` or a batch ``(N, 10)``.

    ``ui`` is ``(2,)`` or ``(N, 2)``: commanded rudder (rad, saturated at 10 deg, rate 5 deg/s) and shaft
    speed (rpm, saturated at 160). Raises ``ValueError`` for ``U <= 0`` or ``n <= 0``, naming the value.
    """
    x2, u2 = _check(x, ui)
    u, v, r, _, _, psi, p, phi, delta, n_rpm = np.ascontiguousarray(x2.T)
    U = np.sqrt(u**2 + v**2)
    _require_positive(U, "The ship must have speed greater than zero", "U", "m/s")
    _require_positive(n_rpm, "The propeller RPM must be greater than zero", "n", "rpm")

    # Nondimensional states and inputs (the rpm -> prime -> rps round trip is kept as in the file).
    W = _G * _NABLA / (L**2 * U**2 / 2)
    u, v, r, p = u / U, v / U, r * L / U, p * L / U
    n_c = (u2[:, 1] / 60 * L / U) * U / L
    n = (n_rpm / 60 * L / U) * U / L

    delta_dot = np.clip(np.clip(u2[:, 0], -DELTA_MAX, DELTA_MAX) - delta, -DDELTA_MAX, DDELTA_MAX)
    n_c = np.clip(n_c, -N_MAX_RPM / 60, N_MAX_RPM / 60)
    tm = np.where(n > 0.3, 5.65 / n, 18.83)
    n_dot = (n_c - n) / tm * 60

    vR = _GA * v + _CRR * r + _CRRRR * r * r * r + _CRRRV * r * r * v
    uP = u * ((1 - _WP) + _TAU * ((v + _XP * r) ** 2 + _CPV * v + _CPR * r))
    J = uP * U / (n * _D)
    KT = 0.527 - 0.455 * J
    uR = uP * _EPS * np.sqrt(1 + 8 * _KK * KT / (np.pi * J**2))
    alphaR = delta + np.arctan(vR / uR)
    FN = _FN_COEF * (uR**2 + vR**2) * np.sin(alphaR)
    T = 2 * _D**4 / (U**2 * L**2) * KT * n * np.abs(n)

    cos_d, sin_d = np.cos(delta), np.sin(delta)
    X = (
        _XUU * u**2 + (1 - _T_DED) * T + _XVR * v * r + _XVV * v**2 + _XRR * r**2 + _XPHIPHI * phi**2
        + _CRX * FN * sin_d + (_M + _MY) * v * r
    )  # fmt: skip
    Y, K, N = _YKN @ _basis(v, r, p, phi)
    fn_cos, ur = FN * cos_d, u * r
    Y += (1 + _AH) * fn_cos - (_M + _MX) * ur
    K += -(1 + _AH) * _ZR * fn_cos + _MX * _LX * ur - W * _GM * phi
    N += (_XR + _AH * _XH) * fn_cos

    s1, s2 = U**2 / L, U**2 / L**2
    cos_psi, sin_psi, cos_phi = np.cos(psi), np.sin(psi), np.cos(phi)
    xdot = np.stack(
        [
            X * s1 / _M11,
            -((-_M33 * _M44 * Y + _M32 * _M44 * K + _M42 * _M33 * N) / _DETM) * s1,
            ((-_M42 * _M33 * Y + _M32 * _M42 * K + N * _M22 * _M33 - N * _M32**2) / _DETM) * s2,
            (cos_psi * u - sin_psi * cos_phi * v) * U,
            (sin_psi * u + cos_psi * cos_phi * v) * U,
            cos_phi * r * (U / L),
            ((-_M32 * _M44 * Y + K * _M22 * _M44 - K * _M42**2 + _M32 * _M42 * N) / _DETM) * s2,
            p * (U / L),
            delta_dot,
            n_dot,
        ],
        axis=-1,
    )
    if np.ndim(x) == 1:
        return xdot[0], U[0]
    return xdot, U


def _xdot(x: Array, ui: Array) -> Array:
    """``container`` without the speed output, as an ODE right-hand side for the integrators."""
    return container(x, ui)[0]


Method = Literal["euler", "rk4"]


def step(x: Array, ui: Array, h: float = H, method: Method = "rk4") -> Array:
    """Advance ``x`` by one step ``h`` with ``ui`` held constant (MSS ``rk4.m`` or ``euler2.m``)."""
    return INTEGRATORS[method](_xdot, x, ui, h)


def simulate(x0: Array, ui: Array, duration_s: float, h: float = H, method: Method = "rk4") -> Array:
    """Integrate ``x0`` for ``round(duration_s / h)`` steps under constant ``ui``; return every state.

    Returns ``(steps + 1, *x0.shape)``: the state before each step, then the final state.
    """
    steps = round(duration_s / h)
    out = np.empty((steps + 1, *np.shape(x0)))
    out[0] = x0
    for k in range(steps):
        out[k + 1] = step(out[k], ui, h, method)
    return out
