"""The container-ship port against the reference produced by the original MSS ``container.m``.

Every ``tests/data/container/*.case.json`` is one reference case (initial state, integrator, step, a
piecewise-constant input schedule and the CSV it must reproduce): adding a case is adding a file.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from envs.ship.container import container, step

DATA = Path(__file__).resolve().parents[1] / "data" / "container"
CASE_FILES = sorted(DATA.glob("*.case.json"))


@dataclass(frozen=True)
class Case:
    name: str
    method: str
    h: float
    x0: np.ndarray
    switch_steps: np.ndarray  # step index from which each input row applies (inputs at t_k = k h)
    inputs: np.ndarray  # (k, 2) delta_c rad, n_c rpm
    reference: np.ndarray  # rows t, u..n, U

    @property
    def steps(self) -> int:
        return round(self.reference[-1, 0] / self.h)

    def input_at(self, k: int, mirror: bool) -> np.ndarray:
        ui = self.inputs[np.searchsorted(self.switch_steps, k, side="right") - 1].copy()
        if mirror:
            ui[0] = -ui[0]
        return ui


def load_case(path: Path) -> Case:
    spec = json.loads(path.read_text())
    return Case(
        name=path.name.removesuffix(".case.json"),
        method=spec["method"],
        h=float(spec["h"]),
        x0=np.asarray(spec["x0"], float),
        switch_steps=np.array([round(i["t_s"] / spec["h"]) for i in spec["inputs"]]),
        inputs=np.array([[i["delta_c"], i["n_c"]] for i in spec["inputs"]], float),
        reference=np.loadtxt(DATA / spec["csv"], delimiter=",", skiprows=1),
    )


CASES = {c.name: c for c in map(load_case, CASE_FILES)}


@cache
def trajectories(method: str, h: float) -> dict[tuple[str, bool], np.ndarray]:
    """Simulate every case of one integrator in one batch, each also with its rudder mirrored."""
    group = [c for c in CASES.values() if c.method == method and c.h == h]
    rows = [(c, m) for c in group for m in (False, True)]
    steps = max(c.steps for c in group)
    x = np.array([c.x0 for c, _ in rows])
    out = np.empty((steps + 1, len(rows), 10))
    out[0] = x
    for k in range(steps):
        ui = np.array([c.input_at(k, m) for c, m in rows])
        x = step(x, ui, h, method)
        out[k + 1] = x
    return {(c.name, m): out[: c.steps + 1, i] for i, (c, m) in enumerate(rows)}


def trajectory(case: Case, mirror: bool = False) -> np.ndarray:
    return trajectories(case.method, case.h)[case.name, mirror]


def test_reference_cases_present() -> None:
    assert {"caseA", "caseB", "caseA_rk4", "caseB_rk4"} <= set(CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_reproduces_reference_csv(name: str) -> None:
    case = CASES[name]
    traj = trajectory(case)
    saved = traj[np.round(case.reference[:, 0] / case.h).astype(int)]
    np.testing.assert_allclose(saved[-1, 3:5], case.reference[-1, 4:6], rtol=0, atol=1e-6)
    np.testing.assert_allclose(saved, case.reference[:, 1:11], rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(np.hypot(saved[:, 0], saved[:, 1]), case.reference[:, 11], rtol=1e-9)


@pytest.mark.parametrize("name", sorted(CASES))
def test_mirrored_rudder_mirrors_path(name: str) -> None:
    case = CASES[name]
    a, b = trajectory(case), trajectory(case, mirror=True)
    flip = np.array([1, -1, -1, 1, -1, -1, -1, -1, -1, 1.0])  # u v r x y psi p phi delta n
    np.testing.assert_allclose(b, a * flip, rtol=1e-9, atol=1e-9)


def _at_heading(traj: np.ndarray, psi: float) -> tuple[float, float]:
    """(x, y) where the heading first reaches ``psi`` (linear interpolation between steps)."""
    k = int(np.argmax(traj[:, 5] >= psi))
    w = (psi - traj[k - 1, 5]) / (traj[k, 5] - traj[k - 1, 5])
    x, y = (1 - w) * traj[k - 1, 3:5] + w * traj[k, 3:5]
    return float(x), float(y)


@pytest.mark.parametrize(
    ("name", "advance", "transfer", "tactical"),
    [("caseB", 938.2, 641.1, 1420.4), ("caseB_rk4", 937.6, None, 1420.5)],
)
def test_turning_circle_matches_reference(
    name: str, advance: float, transfer: float | None, tactical: float
) -> None:
    traj = trajectory(CASES[name])
    x90, y90 = _at_heading(traj, np.pi / 2)
    assert x90 == pytest.approx(advance, abs=0.06)
    if transfer is not None:
        assert y90 == pytest.approx(transfer, abs=0.06)
    assert _at_heading(traj, np.pi)[1] == pytest.approx(tactical, abs=0.06)


def test_xdot_at_x0_matches_reference() -> None:
    ref = np.loadtxt(DATA / "xdot.csv", delimiter=",", skiprows=1, usecols=range(1, 14))
    x0 = np.array([7, 0, 0, 0, 0, 0, 0, 0, 0, 70.0])
    xdot, U = container(np.tile(x0, (len(ref), 1)), ref[:, :2])
    np.testing.assert_allclose(xdot, ref[:, 2:12], rtol=1e-12, atol=0)
    np.testing.assert_allclose(U, ref[:, 12], rtol=1e-12)
    for row, expected in zip(ref, xdot, strict=True):  # the single-state form gives the same numbers
        np.testing.assert_array_equal(container(x0, row[:2])[0], expected)


def test_batch_equals_one_by_one() -> None:
    rng = np.random.default_rng(0)
    x = np.column_stack(
        [rng.uniform(3, 9, 16), rng.normal(0, 0.5, (16, 2)), rng.normal(0, 500, (16, 2)),
         rng.uniform(-np.pi, np.pi, 16), rng.normal(0, 0.01, (16, 2)), rng.normal(0, 0.1, 16),
         rng.uniform(30, 150, 16)]
    )  # fmt: skip
    ui = np.column_stack([rng.uniform(-0.3, 0.3, 16), rng.uniform(20, 200, 16)])
    batch, U = container(x, ui)
    for i in range(16):
        one, u_one = container(x[i], ui[i])
        np.testing.assert_allclose(one, batch[i], rtol=1e-14, atol=1e-300)
        assert u_one == pytest.approx(U[i], rel=1e-15)


@pytest.mark.parametrize(
    ("state", "match"),
    [
        ([0, 0, 0, 0, 0, 0, 0, 0, 0, 70], r"speed greater than zero \(U = 0\.0 m/s\)"),
        ([7, 0, 0, 0, 0, 0, 0, 0, 0, 0], r"RPM must be greater than zero \(n = 0\.0 rpm\)"),
        ([7, 0, 0, 0, 0, 0, 0, 0, 0, -5], r"RPM must be greater than zero \(n = -5\.0 rpm\)"),
    ],
)
def test_invalid_state_raises_naming_value(state: list[float], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        container(np.array(state, float), np.array([0.0, 70.0]))


def test_invalid_batch_names_ship_and_shapes() -> None:
    x = np.tile([7, 0, 0, 0, 0, 0, 0, 0, 0, 70.0], (3, 1))
    x[2, 9] = -1.0
    with pytest.raises(ValueError, match=r"n = -1\.0 rpm for ship 2"):
        container(x, np.tile([0.0, 70.0], (3, 1)))
    with pytest.raises(ValueError, match=r"ui must have shape"):
        container(x, np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"x must have shape"):
        container(np.zeros(9), np.zeros(2))
