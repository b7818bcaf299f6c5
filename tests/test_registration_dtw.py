"""Dynamic time warping as the alternative to the landmark warp (asm.registration, extra dtw).

Synthetic force profiles whose true warp is known: a profile shifted by a whole number of
samples is warped back exactly where the force varies, by any other shift to within half a
sample (DTW matches samples); a piecewise-linear warp is recovered to within one sample. On
the insertion-like library of tests/test_registration.py (a landing that moves with depth,
over a friction that grows with depth) the DTW warp and the landmark warp put every
recording's landing at the same registered phase, within one sample; plain DTW of the force
values does not (it warps the friction levels onto each other).
"""

import importlib.util
import sys
import types

import numpy as np
import pytest

from asm import load, save
from asm.lwr_rbf import LWRRBFRegressor
from asm.registration import (
    RegisteredRegressor,
    detect_force_rise,
    dtw_register,
    dtw_warp,
    landmark_register,
)
from asm.table import stack_table

N = 201
S = np.linspace(0.0, 1.0, N)
ONE = 1.0 / (N - 1)  # one sample in s
DEPTHS = (0.04, 0.06, 0.08, 0.10, 0.12, 0.14, 0.16)

needs_dtw = pytest.mark.skipif(
    importlib.util.find_spec("dtw") is None,
    reason="the optional extra 'dtw' (dtw-python) is not installed",
)


def smooth(u):
    """A contact bump at 0.25, then a rise to a 3 N press at 0.5 (N); varies on all of 0.15-0.65."""
    return 1.5 * np.exp(-(((u - 0.25) / 0.05) ** 2)) + 3.0 / (1.0 + np.exp(-(u - 0.5) / 0.03))


def varies(f, s):
    """Samples where the force varies (|df/ds| > 1 N per unit s): there the warp is determined."""
    return np.abs(np.gradient(f, s)) > 1.0


def landing(depth):
    return 0.80 + 1.25 * (depth - 0.04)


def wrench(depth, s):
    """As in tests/test_registration.py: a lateral force; Fz = friction (grows with h) + step."""
    fz = 0.5 + 4.0 * depth * s + np.where(s >= landing(depth), 2.5, 0.0)
    return np.column_stack([np.sin(3.0 * s) * depth, fz])


@needs_dtw
@pytest.mark.parametrize("samples", [4, 10, -7, 4.74, -6.26])
def test_a_known_shift_is_recovered(samples):
    d = samples * ONE
    f, ref = smooth(S - d), smooth(S)
    u = dtw_warp(S, f, S, ref)
    on = varies(f, S)
    assert on.sum() > 60
    err = np.abs(u - (S - d))[on]
    whole = float(samples).is_integer()
    assert err.max() <= (1e-12 if whole else 0.5 * ONE + 1e-12), err.max() / ONE
    assert np.all(np.diff(u) >= 0)  # monotone everywhere, flat stretches included


@needs_dtw
def test_a_known_piecewise_linear_warp_is_recovered():
    """Rates 0.83, 1.08, 1.07 of the reference's: the values are matched to half a sample.

    The slopes of a stretched profile are those of the reference times the rate, so
    derivative DTW (the default) matches them within the few samples that 17 % of slope
    costs (measured 2.7; bound 3), plain DTW within half a sample (one sample bound).
    """
    w = np.interp(S, [0.0, 0.3, 0.55, 1.0], [0.0, 0.25, 0.52, 1.0])  # recording -> reference
    f = smooth(w)  # the reference's profile seen through the warp
    on = varies(f, S)
    assert np.abs(dtw_warp(S, f, S, smooth(S), derivative=False) - w)[on].max() <= ONE
    assert np.abs(dtw_warp(S, f, S, smooth(S)) - w)[on].max() <= 3 * ONE
    # a recording of 301 samples against the reference's 201, in a band of 0.2
    s2 = np.linspace(0.0, 1.0, 301)
    w2 = np.interp(s2, [0.0, 0.3, 0.55, 1.0], [0.0, 0.25, 0.52, 1.0])
    u2 = dtw_warp(s2, smooth(w2), S, smooth(S), window=0.2, derivative=False)
    assert np.abs(u2 - w2)[varies(smooth(w2), s2)].max() <= ONE


@needs_dtw
def test_the_dtw_warp_and_the_landmark_warp_agree_on_the_landings():
    W = [wrench(h, S) for h in DEPTHS]
    E = np.array([[detect_force_rise(S, w[:, 1])] for w in W])
    u_landmark, m = landmark_register([S] * len(W), E)
    ref = DEPTHS.index(0.10)
    u_dtw = dtw_register([S] * len(W), W, reference=ref)
    u_plain = dtw_register([S] * len(W), W, reference=ref, derivative=False)
    target = detect_force_rise(S, W[ref][:, 1])  # the reference's landing
    assert abs(target - m[0]) <= ONE  # the mean landing: the landings are linear in depth
    for i, w in enumerate(W):
        # the registered landing: where the registered force crosses half the step
        at_l = detect_force_rise(u_landmark[i], w[:, 1])
        at_d = detect_force_rise(u_dtw[i], w[:, 1])
        assert at_l == pytest.approx(m[0], abs=ONE)
        assert at_d == pytest.approx(target, abs=ONE)
        assert at_d == pytest.approx(at_l, abs=ONE)
    # DTW of the values warps the friction levels onto each other, and the landings apart
    plain = [abs(np.interp(e[0], S, u) - m[0]) / ONE for e, u in zip(E, u_plain, strict=True)]
    assert max(plain) > 20


@needs_dtw
def test_the_registered_model_on_dtw_landmarks_predicts_a_held_out_landing():
    X, y = stack_table([[h] for h in DEPTHS], [S] * len(DEPTHS), [wrench(h, S) for h in DEPTHS])
    kw = {"base": LWRRBFRegressor(n_basis=80), "channel": 1, "warp": "lwr"}
    by_dtw = RegisteredRegressor(event="dtw", **kw).fit(X, y)
    by_rise = RegisteredRegressor(event="force_rise", **kw).fit(X, y)
    assert by_dtw.detected_.all()
    # each recording's landmark: the first sample of its step; the detector's: mid-sample
    np.testing.assert_allclose(by_dtw.event_phases_, by_rise.event_phases_, atol=ONE)
    h = 0.13  # held out
    p = by_dtw.profile([h])(S)[:, 1]
    assert detect_force_rise(S, p) == pytest.approx(landing(h), abs=ONE)


@needs_dtw
def test_a_dtw_registered_model_is_saved_and_loaded(tmp_path):
    X, y = stack_table([[h] for h in DEPTHS], [S] * len(DEPTHS), [wrench(h, S) for h in DEPTHS])
    reg = RegisteredRegressor(base=LWRRBFRegressor(n_basis=30), event="dtw", dtw_window=0.2)
    reg.fit(X, y)
    save(reg, tmp_path / "reg.npz")
    back = load(tmp_path / "reg.npz")
    q = np.column_stack([np.full(N, 0.13), S])
    np.testing.assert_array_equal(back.predict(q), reg.predict(q))
    assert (back.event, back.dtw_window, back.dtw_landmarks) == ("dtw", 0.2, 1)


def test_without_the_extra_the_error_names_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "dtw", None)  # import dtw raises ModuleNotFoundError
    with pytest.raises(ImportError, match=r"optional extra 'dtw' \(dtw-python\).*asm\[dtw\]"):
        dtw_warp(S, smooth(S), S, smooth(S))
    X, y = stack_table([[h] for h in DEPTHS[:2]], [S] * 2, [wrench(h, S) for h in DEPTHS[:2]])
    with pytest.raises(ImportError, match=r"asm\[dtw\]"):
        RegisteredRegressor(event="dtw").fit(X, y)
    monkeypatch.setitem(sys.modules, "dtw", types.ModuleType("dtw"))  # PyPI's other "dtw"
    with pytest.raises(ImportError, match=r"is another package: pip install dtw-python"):
        dtw_warp(S, smooth(S), S, smooth(S))


@needs_dtw
def test_bad_arguments_are_named():
    f = smooth(S)
    with pytest.raises(ValueError, match=r"^window: expected a band half-width in \(0, 1\]"):
        dtw_warp(S, f, S, f, window=0.0)
    with pytest.raises(ValueError, match=r"^s: expected strictly increasing progress"):
        dtw_warp(S[::-1], f, S, f)
    with pytest.raises(ValueError, match=r"^force_ref: expected finite values of shape \(201,\)"):
        dtw_warp(S, f, S, f[:-1])
    with pytest.raises(ValueError, match=r"^derivative: expected True or False"):
        dtw_warp(S, f, S, f, derivative="yes")
    with pytest.raises(ValueError, match=r"^reference: expected an index in \[0, 2\)"):
        dtw_register([S, S], [f, f], reference=2)
    with pytest.raises(ValueError, match=r"^forces: expected 2 recordings"):
        dtw_register([S, S], [f])
    X, y = stack_table([[h] for h in DEPTHS[:2]], [S] * 2, [wrench(h, S) for h in DEPTHS[:2]])
    with pytest.raises(ValueError, match=r"^dtw_landmarks: expected an int in \[1, 20\]"):
        RegisteredRegressor(event="dtw", dtw_landmarks=0).fit(X, y)
    with pytest.raises(ValueError, match=r"^dtw_window: expected a band half-width"):
        RegisteredRegressor(event="dtw", dtw_window=2.0).fit(X, y)
