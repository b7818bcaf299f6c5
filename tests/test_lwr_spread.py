"""LWR-RBF's spread, predict(X, return_std=True): the weighted residual variance of the local fit.

Known answers: heteroscedastic white noise of a known level (recovered within a stated
tolerance), and recordings that are exact RBF profiles (no within-recording residual), whose
spread is then the closed form of weighted least squares: the kernel-weighted squared
residuals of the local fit divided by ``1 - sum_i w_i H_ii`` (residuals computed by
``numpy.polyfit`` with the kernel weights, leverages in closed form).
"""

import math

import numpy as np
import pytest

from asm import LWRRBFRegressor, NearestDemoRegressor, load, save
from asm.kernels import tricube
from asm.lwr_rbf import phase_rbf_basis, phase_rbf_design
from asm.synthetic import make_insertion_like_library
from asm.table import stack_table

ALPHA = math.log(100.0)


def _heteroscedastic(T=1000, seed=0):
    """13 depths 4..16 cm, two channels: noise std (0.1 + 2 h)(0.5 + s) N and 0.3 N."""
    rng = np.random.default_rng(seed)
    depths = np.round(np.arange(0.04, 0.1601, 0.01), 4)
    s = np.linspace(0, 1, T)

    def f(h, s):
        return np.column_stack([-(2 + 150 * h * s), 30 * h * np.sin(2 * np.pi * s)])

    P, S, Y = [], [], []
    for h in depths:
        P.append([h])
        S.append(s)
        Y.append(f(h, s) + _sigma(h, s) * rng.standard_normal((T, 2)))
    return stack_table(P, S, Y)


def _sigma(h, s):
    s = np.asarray(s, dtype=float)
    return np.column_stack([(0.1 + 2 * h) * (0.5 + s), np.full_like(s, 0.3)])


@pytest.fixture(scope="module")
def noisy_model():
    X, y = _heteroscedastic()
    return LWRRBFRegressor(n_basis=15).fit(X, y)


@pytest.mark.parametrize("h", [0.07, 0.10, 0.125, 0.14])
def test_heteroscedastic_noise_is_recovered(noisy_model, h):
    # the noise std grows 1.6x from 7 to 14 cm and 3x over s; the estimate follows it: within
    # 8 % on average over s and 25 % at every s in [0.05, 0.95] (a local estimate from about
    # 3 recordings x 70 samples per basis function, ~7 % standard error; measured 0.87-1.22)
    q = np.linspace(0.05, 0.95, 19)
    _, std = noisy_model.profile([h], return_std=True)(q)
    ratio = std / _sigma(h, q)
    assert np.all(np.abs(ratio.mean(axis=0) - 1) < 0.08), ratio.mean(axis=0)
    assert np.all(np.abs(ratio - 1) < 0.25), (ratio.min(), ratio.max())
    # and it is a spread of the noise, not of the model: a homoscedastic channel stays flat
    assert np.ptp(std[:, 1]) < 0.3 * 0.3


def test_predict_return_std_matches_profile_and_mean(noisy_model):
    q = np.linspace(0, 1, 7)
    X = np.column_stack([np.r_[np.full(7, 0.07), np.full(7, 0.125)], np.r_[q, q]])
    mean, std = noisy_model.predict(X, return_std=True)
    np.testing.assert_array_equal(mean, noisy_model.predict(X))
    m1, s1 = noisy_model.profile([0.125], return_std=True)(q)
    np.testing.assert_allclose(mean[7:], m1, rtol=1e-12)
    np.testing.assert_allclose(std[7:], s1, rtol=1e-12)
    m0, s0 = noisy_model.profile([0.125], return_std=True)(0.5)  # a scalar s
    assert m0.shape == s0.shape == (2,)
    np.testing.assert_allclose(s0, noisy_model.profile([0.125], return_std=True)([0.5])[1][0])
    with pytest.raises(ValueError, match="s: expected progress"):
        noisy_model.profile([0.1], return_std=True)(1.5)


def _exact_library(depths, seed=0, n_basis=6, T=200):
    """Recordings that are exact RBF profiles (encoding residual at rounding level)."""
    rng = np.random.default_rng(seed)
    c, w = phase_rbf_basis(n_basis, ALPHA)
    s = np.linspace(0, 1, T)
    Phi = phase_rbf_design(s, c, w, ALPHA)
    V = rng.normal(size=(len(depths), n_basis, 1))
    X, y = stack_table([[h] for h in depths], [s] * len(depths), [Phi @ v for v in V])
    return X, y, Phi, V


@pytest.mark.parametrize("degree", [0, 1])
def test_between_recording_spread_is_the_weighted_least_squares_closed_form(degree):
    depths = [0.04, 0.06, 0.08, 0.10, 0.12, 0.14, 0.16]
    X, y, Phi, V = _exact_library(depths)
    bw = 0.05
    model = LWRRBFRegressor(n_basis=6, bandwidth=bw, degree=degree).fit(X, y)
    h = 0.11
    hs = np.array(depths)
    K = tricube(np.abs(hs - h) / bw)
    act = K > 0
    w = K[act] / K[act].sum()
    F = np.stack([(Phi @ v)[:, 0] for v in V])[act]  # (n_active, T): the profiles
    if degree == 0:
        fitted = w @ F
        resid = F - fitted
        lev = w  # H_ii of a weighted mean
    else:  # the peer: numpy's weighted least squares, one polynomial per progress sample
        coef = np.polyfit(hs[act] - h, F, 1, w=np.sqrt(w))
        resid = F - (np.outer(hs[act] - h, coef[0]) + coef[1])
        hbar = w @ hs[act]
        lev = w * (1 + (hs[act] - hbar) ** 2 / (w @ (hs[act] - hbar) ** 2))
    expected = np.sqrt((w @ resid**2) / (1 - w @ lev))
    _, std = model.profile([h], return_std=True)(np.linspace(0, 1, 200))
    np.testing.assert_allclose(std[:, 0], expected, rtol=1e-6, atol=1e-9)


def test_no_degree_of_freedom_left_gives_only_the_within_recording_spread():
    # two recordings and a locally linear model: the fit interpolates them, so the spread
    # between recordings cannot be estimated (term 0); exact profiles have no other spread
    X, y, _, _ = _exact_library([0.1, 0.2])
    model = LWRRBFRegressor(n_basis=6, degree=1).fit(X, y)
    _, std = model.profile([0.15], return_std=True)(np.linspace(0, 1, 50))
    np.testing.assert_allclose(std, 0.0, atol=1e-6)


def test_spread_survives_save_and_load(tmp_path, noisy_model):
    save(noisy_model, tmp_path / "m.npz")
    back = load(tmp_path / "m.npz")
    q = np.linspace(0, 1, 11)
    np.testing.assert_array_equal(
        back.profile([0.1], return_std=True)(q)[1],
        noisy_model.profile([0.1], return_std=True)(q)[1],
    )


def test_a_model_without_a_spread_says_so():
    X, y, _ = make_insertion_like_library([0.05, 0.1], n_samples=30)
    with pytest.raises(ValueError, match="return_std: NearestDemoRegressor has no model"):
        NearestDemoRegressor().fit(X, y).predict(X, return_std=True)
    with pytest.raises(ValueError, match="return_std: expected True or False"):
        LWRRBFRegressor(n_basis=5).fit(X, y).predict(X, return_std="yes")


def test_the_default_profile_stays_the_plain_mean():
    # asm.skill reads a profile's .std when it has one; LWR's spread is asked for explicitly
    X, y, _ = make_insertion_like_library([0.05, 0.1, 0.15], n_samples=30)
    p = LWRRBFRegressor(n_basis=5).fit(X, y).profile([0.1])
    assert not hasattr(p, "std")
