"""Canonical system: closed forms of the nominal and the phase-stopped phase."""

import math

import numpy as np
import pytest

from asm.phase import CanonicalSystem


def test_nominal_phase_closed_form_and_progress():
    cs = CanonicalSystem(alpha_x=3.0)
    t = np.linspace(0, 2.0, 11)
    x = cs.phase(t, tau=2.0)
    np.testing.assert_allclose(x, np.exp(-3.0 * t / 2.0))
    np.testing.assert_allclose(cs.progress(x), t / 2.0, atol=1e-15)
    # after the nominal end the progress stays at 1
    assert cs.progress(cs.phase(5.0, tau=2.0)) == 1.0


def test_default_alpha_gives_one_percent_at_tau():
    cs = CanonicalSystem()
    assert cs.phase(1.5, tau=1.5) == pytest.approx(0.01)


def test_step_integrates_the_ode_exactly_without_error():
    cs = CanonicalSystem(alpha_x=4.0)
    x = 1.0
    for _ in range(500):
        x = cs.step(x, 0.002, tau=1.0)
    assert x == pytest.approx(math.exp(-4.0), rel=1e-12)


def test_constant_error_slows_the_phase_by_the_predicted_factor():
    cs = CanonicalSystem(alpha_x=4.0, alpha_s=2.0)
    e = np.array([0.3, -0.4])  # ||e||^2 = 0.25 -> factor 1.5
    assert cs.rate_factor(e) == pytest.approx(1.5)
    x, dt, tau = 1.0, 0.001, 0.8
    for _ in range(1000):
        x = cs.step(x, dt, tau, error=e)
    assert x == pytest.approx(math.exp(-4.0 * 1.0 / (tau * 1.5)), rel=1e-12)
    # the derivative agrees with the ODE
    assert cs.derivative(0.5, tau, e) == pytest.approx(-4.0 * 0.5 / (tau * 1.5))


def test_slowdown_factor_composes_with_error():
    cs = CanonicalSystem(alpha_x=2.0, alpha_s=1.0)
    x = cs.step(1.0, 0.1, 1.0, error=[1.0], slowdown=2.0)
    assert x == pytest.approx(math.exp(-2.0 * 0.1 / 4.0))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"alpha_x": 0.0}, "alpha_x"),
        ({"alpha_x": -1.0}, "alpha_x"),
        ({"alpha_s": -0.1}, "alpha_s"),
        ({"alpha_x": float("nan")}, "alpha_x"),
    ],
)
def test_invalid_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        CanonicalSystem(**kwargs).step(1.0, 0.01, 1.0)


def test_invalid_arguments():
    cs = CanonicalSystem()
    with pytest.raises(ValueError, match="dt"):
        cs.step(1.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="tau"):
        cs.step(1.0, 0.01, -1.0)
    with pytest.raises(ValueError, match="slowdown"):
        cs.step(1.0, 0.01, 1.0, slowdown=0.0)
    with pytest.raises(ValueError, match="error"):
        cs.step(1.0, 0.01, 1.0, error=[np.nan])
    with pytest.raises(ValueError, match="x: expected phase values"):
        cs.progress([0.0])
