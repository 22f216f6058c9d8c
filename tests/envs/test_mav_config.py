"""Config validation, randomisation spans and the PPM cast (property test)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from pydantic import ValidationError

from envs.mav.config import MIXED_MIXING, ActionConfig, MavConfig
from envs.mav.params import MavParams, sample
from envs.mav.ppm import PpmCast


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"string": {"length_m": -1.0}}, "string.length_m"),
        ({"randomisation": {"mass_scale": (1.2, 1.0)}}, "randomisation.mass_scale"),
        ({"randomisation": {"tau_motor_s": (0.0, 0.1)}}, "tau_motor_s"),
        ({"control_hz": 7.0}, "control_hz"),
        ({"substep_s": 0.01}, "substep_s"),
        ({"action": {"trim_us": (2000.0, 1690.0, 1500.0, 1500.0)}}, "trim_us"),
        ({"airframe": {"kappa": 2.0}}, "airframe.kappa"),
        ({"airframe": {"bogus": 1.0}}, "airframe.bogus"),
    ],
)
def test_invalid_values_are_rejected_naming_the_field(kwargs: dict, field: str) -> None:
    with pytest.raises(ValidationError, match=field.replace(".", r"\.")):
        MavConfig(**kwargs)


@pytest.mark.parametrize("hz", [5.0, 10.0, 20.0, 50.0])
def test_control_rates_keep_the_substep_fixed(hz: float) -> None:
    cfg = MavConfig(control_hz=hz)
    assert cfg.substeps * cfg.substep_s == pytest.approx(1.0 / hz)


def test_randomisation_draws_within_spans_and_off_gives_nominal() -> None:
    cfg = MavConfig()
    p = MavParams.nominal(cfg, 2000)
    sample(p, cfg, np.ones(2000, bool), np.random.default_rng(0))
    r, a = cfg.randomisation, cfg.airframe
    assert a.mass_kg * r.mass_scale[0] <= p.mass.min() < p.mass.max() <= a.mass_kg * r.mass_scale[1]
    assert (
        r.string_stiffness_n_per_m[0] <= p.string_k.min() < p.string_k.max() <= r.string_stiffness_n_per_m[1]
    )
    assert np.linalg.norm(p.force_dist, axis=0).max() <= r.disturbance_force_n[1] + 1e-12
    assert p.action_latency.min() == 0 and p.action_latency.max() == round(
        r.action_latency_s[1] / cfg.substep_s
    )
    assert np.unique(p.c1[0] / p.c1[1]).size > 1  # left and right thrust drawn independently
    off = MavConfig(randomisation={"enabled": False})
    q = MavParams.nominal(off, 3)
    sample(q, off, np.ones(3, bool), np.random.default_rng(0))
    assert np.all(q.mass == a.mass_kg) and np.all(q.string_length == off.string.length_m)


def test_randomising_some_rows_leaves_the_others() -> None:
    cfg = MavConfig()
    p = MavParams.nominal(cfg, 4)
    rows = np.array([True, False, True, False])
    sample(p, cfg, rows, np.random.default_rng(0))
    assert np.all(p.mass[~rows] == cfg.airframe.mass_kg) and np.all(p.mass[rows] != cfg.airframe.mass_kg)


actions = arrays(np.float64, (6, 3, 4), elements=st.floats(-1e6, 1e6, allow_nan=False))


@settings(max_examples=60, deadline=None)
@given(
    actions=actions, zeta=st.floats(1.0, 800.0), mixed=st.booleans(), hz=st.sampled_from([5.0, 10.0, 50.0]),
    envelope=st.sampled_from(["rig", "per_step"]),
)  # fmt: skip
def test_ppm_rate_limited_and_in_range_whatever_the_action(
    actions: np.ndarray, zeta: float, mixed: bool, hz: float, envelope: str
) -> None:
    cfg = ActionConfig(
        envelope=envelope, zeta_us=zeta, mixing=MIXED_MIXING if mixed else ActionConfig().mixing
    )
    cast = PpmCast(cfg, hz)
    step = zeta if envelope == "per_step" else min(zeta, 1000.0 / hz)
    assert cast.step_us == pytest.approx(step)
    ppm, delta = np.tile(cast.trim, (3, 1)), np.zeros((3, 4))
    for a in actions:
        new = cast.step(ppm, delta, a)
        assert np.all(np.abs(new - ppm) <= step + 1e-9)
        assert np.all((new >= 1100.0) & (new <= 1900.0))
        act = cast.actuators_us(new)
        assert np.all((act >= 1100.0) & (act <= 1900.0))
        ppm, delta = new, new - ppm


def test_ppm_cast_rejects_non_finite_and_mixes() -> None:
    cast = PpmCast(ActionConfig(mixing=MIXED_MIXING, trim_us=(1690.0, 1500.0, 1500.0, 1500.0)), 5.0)
    with pytest.raises(ValueError, match="non-finite"):
        cast.step(np.tile(cast.trim, (1, 1)), np.zeros((1, 4)), np.array([[np.nan, 0, 0, 0]]))
    act = cast.actuators_us(np.array([[1690.0, 1550.0, 1600.0, 1450.0]]))[0]
    np.testing.assert_allclose(act, [1740.0, 1640.0, 1550.0, 1650.0])
    np.testing.assert_allclose(cast.actuators_us(cast.channels_for_motor_fraction(0.5)[None]), [[1500.0] * 4])
