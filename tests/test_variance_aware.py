"""Variance-aware gains (issue 14, §2): closed-form gains, dead-bands, the spread helpers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asm.admittance import AdmittanceAdapter
from asm.coupling import ForceCoupling, variance_shaped_error
from asm.data import DemonstrationLibrary
from asm.lwr_rbf import LWRRBFRegressor
from asm.skill import GridStd, wrench_std

J3 = np.eye(3)


# ---------------------------------------------------------------- ForceCoupling
def test_inverse_scaling_closed_form_gains():
    c = ForceCoupling(K1=2.0, K2=1.0, variance_scaling="inverse", sigma_ref=2.0)
    z = c(J3, [1.0, 1.0, 1.0], [0.0, 0.0, 0.0], sigma=[0.0, 2.0, 6.0])
    # gain_c = K1 K2 / (1 + sigma_c / sigma_ref) = 2 / (1, 2, 4)
    np.testing.assert_allclose(z, [2.0, 1.0, 0.5])


def test_inverse_scaling_per_channel_reference_and_selected_channels():
    c = ForceCoupling(K1=1.0, channels=(0, 2), variance_scaling="inverse", sigma_ref=[1.0, 3.0])
    # sigma of all rows: the selected ones (1, 3) are used
    z = c(J3, [1.0, 1.0, 1.0], np.zeros(3), sigma=[1.0, 5.0, 3.0])
    np.testing.assert_allclose(z, [0.5, 0.0, 0.5])
    z2 = c(J3, [1.0, 1.0, 1.0], np.zeros(3), sigma=[1.0, 3.0])  # the selected only
    np.testing.assert_allclose(z2, z)


def test_deadband_zero_inside_linear_outside():
    c = ForceCoupling(K1=1.0, deadband_k=2.0)
    np.testing.assert_allclose(c(J3, [3.0, 1.0, -5.0], np.zeros(3), sigma=np.ones(3)), [1, 0, -3])
    es = np.linspace(-6.0, 6.0, 49)
    out = np.array([c(J3, [e, 0, 0], np.zeros(3), sigma=np.ones(3))[0] for e in es])
    inside = np.abs(es) <= 2.0
    assert np.all(out[inside] == 0.0)
    np.testing.assert_allclose(out[~inside], es[~inside] - 2.0 * np.sign(es[~inside]))


def test_mahalanobis_deadband_with_covariance():
    cov = np.diag([4.0, 1.0, 1.0])
    c = ForceCoupling(K1=1.0, deadband_k=1.0)
    np.testing.assert_allclose(c(J3, [2.0, 0, 0], np.zeros(3), sigma=cov), 0.0)  # d = 1
    np.testing.assert_allclose(c(J3, [4.0, 0, 0], np.zeros(3), sigma=cov), [2.0, 0, 0])  # d = 2
    full = np.array([[2.0, 1.0], [1.0, 2.0]])
    e = variance_shaped_error([1.0, 1.0], full, deadband_k=0.5)
    d = math.sqrt(2.0 / 3.0)  # e^T Sigma^-1 e with Sigma^-1 e = (1/3, 1/3)
    np.testing.assert_allclose(e, np.full(2, 1.0 - 0.5 / d))


def test_deadband_then_scaling():
    e = variance_shaped_error(
        [3.0], [1.0], variance_scaling="inverse", sigma_ref=1.0, deadband_k=1.0
    )
    np.testing.assert_allclose(e, [1.0])  # (3 - 1) / (1 + 1)


def test_options_off_by_default_sigma_ignored():
    J = np.random.default_rng(0).normal(size=(6, 7))
    F, Fd = np.arange(6.0), np.ones(6)
    c = ForceCoupling(K1=10.0, K2=1.0)
    np.testing.assert_array_equal(c(J, F, Fd), c(J, F, Fd, sigma=np.ones(6)))
    assert repr(c) == "ForceCoupling(K1=10.0, K2=1.0, channels=None)"
    assert c.variance_scaling is None and c.deadband_k is None


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"variance_scaling": "sqrt"}, "variance_scaling"),
        ({"variance_scaling": "inverse", "sigma_ref": -1.0}, "sigma_ref"),
        ({"variance_scaling": "inverse", "sigma_ref": [1.0, np.nan]}, "sigma_ref"),
        ({"deadband_k": -0.5}, "deadband_k"),
        ({"deadband_k": np.inf}, "deadband_k"),
        ({"channels": (0, 1), "variance_scaling": "inverse", "sigma_ref": [1, 2, 3]}, "sigma_ref"),
    ],
)
def test_bad_options_name_the_argument(kw, name):
    with pytest.raises(ValueError, match=name):
        ForceCoupling(**kw)


@pytest.mark.parametrize(
    "sigma",
    [None, np.ones(2), np.full(3, np.nan), [-1.0, 1.0, 1.0], np.zeros((3, 3))],
)
def test_bad_sigma_names_sigma(sigma):
    c = ForceCoupling(K1=1.0, deadband_k=1.0)
    with pytest.raises(ValueError, match="sigma"):
        c(J3, [1.0, 2.0, 3.0], np.zeros(3), sigma=sigma)


# ---------------------------------------------------------------- AdmittanceAdapter
def _first_order_offset(e, k=2000.0, d=200.0, dt=1e-3):
    """One exact step of d x' + k x = -e from rest (wrench on the tool: sign -1)."""
    return -(1.0 - math.exp(-k / d * dt)) / k * np.asarray(e)


def test_admittance_inverse_scaling_closed_form():
    ref = np.array([2.0, 2.0, 2.0, 0.1, 0.1, 0.1])
    a = AdmittanceAdapter(variance_scaling="inverse", sigma_ref=ref)
    sigma = np.array([0.0, 2.0, 6.0, 0.0, 0.0, 0.0])
    dp, drot = a.step(1e-3, [1.0, 1.0, 1.0], [0.0, 0.0, 0.0], sigma=sigma)
    np.testing.assert_allclose(dp, _first_order_offset([1.0, 0.5, 0.25]), rtol=1e-12)
    np.testing.assert_allclose(drot, 0.0)


def test_admittance_deadband_inside_relaxes_outside_linear():
    a = AdmittanceAdapter(deadband_k=1.0)
    dp, _ = a.step(1e-3, [0.9, -0.5, 0.0], [0.0, 0.0, 0.0], sigma=np.ones(6))
    np.testing.assert_array_equal(dp, 0.0)
    a.reset()
    dp, _ = a.step(1e-3, [3.0, 0.0, 0.0], [0.0, 0.0, 0.0], sigma=np.ones(6))
    np.testing.assert_allclose(dp, _first_order_offset([2.0, 0.0, 0.0]), rtol=1e-12)


def test_admittance_shaping_in_tool_frame_then_rotated():
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # 90 deg about z
    a = AdmittanceAdapter(deadband_k=1.0)
    sigma = np.array([1.0, 10.0, 1.0, 1.0, 1.0, 1.0])
    dp, _ = a.step(1e-3, [3.0, 5.0, 0.0], [0.0, 0.0, 0.0], R, sigma=sigma)
    # tool frame: (2, 0, 0) after the dead-band; world: R (2, 0, 0) = (0, 2, 0)
    np.testing.assert_allclose(dp, _first_order_offset([0.0, 2.0, 0.0]), atol=1e-15)


def test_admittance_default_unchanged_and_bad_sigma_keeps_state():
    a, b = AdmittanceAdapter(), AdmittanceAdapter()
    for _ in range(3):
        np.testing.assert_array_equal(
            a.step(1e-3, [1.0, 2.0, 3.0], [0.1, 0.2, 0.3]),
            b.step(1e-3, [1.0, 2.0, 3.0], [0.1, 0.2, 0.3], sigma=np.ones(6)),
        )
    c = AdmittanceAdapter(variance_scaling="inverse")
    c.step(1e-3, [1.0, 0.0, 0.0], [0.0, 0.0, 0.0], sigma=np.ones(6))
    before = c.offset_
    with pytest.raises(ValueError, match="sigma"):
        c.step(1e-3, [1.0, 0.0, 0.0], [0.0, 0.0, 0.0], sigma=np.ones(5))
    with pytest.raises(ValueError, match="sigma"):
        c.step(1e-3, [1.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(c.offset_, before)
    with pytest.raises(ValueError, match="sigma_ref"):
        AdmittanceAdapter(variance_scaling="inverse", sigma_ref=[1.0, 2.0, 3.0])


# ---------------------------------------------------------------- standard deviations
def _two_level_library():
    """Two constant recordings at params 0 and 1 with wrench 0 and 2 (one channel)."""
    s = np.linspace(0.0, 1.0, 21)
    X = np.vstack([np.column_stack([np.full(21, h), s]) for h in (0.0, 1.0)])
    y = np.concatenate([np.zeros(21), np.full(21, 2.0)])[:, None]
    return DemonstrationLibrary.from_table(X, y, ["h"]), X, y


def test_library_spread_known_answer():
    lib, X, y = _two_level_library()
    model = LWRRBFRegressor(n_basis=5).fit(X, y)
    g = np.linspace(0, 1, 7)
    # midway: equal tricube weights, deviations of 0 and 2 from the LWR mean mu (~1)
    mu = model.profile([0.5])(g)[:, 0]
    sd = wrench_std(model, [0.5], library=lib, n_grid=7)
    np.testing.assert_allclose(sd(g)[:, 0], np.sqrt(0.5 * (mu**2 + (2 - mu) ** 2)), rtol=1e-12)
    np.testing.assert_allclose(sd(g)[:, 0], 1.0, atol=0.06)
    # at h = 0: weights 1 and (1 - (1 / 1.5)^3)^3 (auto bandwidth 1.5)
    w = (1.0 - (1.0 / 1.5) ** 3) ** 3
    mu0 = model.profile([0.0])(g)[:, 0]
    sd0 = wrench_std(model, [0.0], library=lib, n_grid=7)(g)[:, 0]
    np.testing.assert_allclose(sd0, np.sqrt((mu0**2 + w * (2 - mu0) ** 2) / (1 + w)), rtol=1e-12)


def test_wrench_std_needs_a_library_without_model_std():
    lib, X, y = _two_level_library()
    model = LWRRBFRegressor(n_basis=5).fit(X, y)
    with pytest.raises(ValueError, match="library"):
        wrench_std(model, [0.5])
    with pytest.raises(ValueError, match="n_grid"):
        wrench_std(model, [0.5], library=lib, n_grid=1)


def test_wrench_std_uses_the_gmr_std():
    from asm.hmm_gmr import HMMGMRRegressor

    rng = np.random.default_rng(0)
    s = np.linspace(0, 1, 60)
    X = np.concatenate([s, s, s])[:, None]
    y = np.concatenate([np.sin(3 * s) + 0.1 * rng.standard_normal(60) for _ in range(3)])
    m = HMMGMRRegressor(n_states=3, random_state=0).fit(X, y[:, None])
    sd = wrench_std(m)
    _, ref = m.predict(np.array([[0.4]]), return_std=True)
    np.testing.assert_allclose(sd(0.4), np.ravel(ref))


def test_grid_std_interpolates_and_checks_s():
    g = GridStd(np.array([[0.0, 1.0], [2.0, 1.0]]))
    np.testing.assert_allclose(g(0.25), [0.5, 1.0])
    np.testing.assert_allclose(g(np.array([0.0, 1.0])), [[0.0, 1.0], [2.0, 1.0]])
    with pytest.raises(ValueError, match="s:"):
        g(1.5)


# ---------------------------------------------------------------- the experiments' hooks
def test_sigma_tap_passes_sigma_at_the_last_progress():
    from sim.pushing.variance import SigmaTap

    c = ForceCoupling(K1=1.0, variance_scaling="inverse", sigma_ref=1.0)
    tap = SigmaTap(lambda s: np.zeros(3), lambda s: np.full(3, 4.0 * s), c)
    fd = tap.profile(0.25)  # sigma = 1 at s = 0.25: half the gain
    np.testing.assert_allclose(tap.coupling(J3, np.ones(3), fd), 0.5)
    tap.profile(0.0)
    np.testing.assert_allclose(tap.coupling(J3, np.ones(3), fd), 1.0)


@pytest.mark.slow
def test_variance_comparison_small_run(tmp_path):
    from sim.insertion.variance import VARIANTS, variant_adapter
    from sim.variance_study import run_variance_comparison

    out = run_variance_comparison(
        seeds=[0], n_jobs=1, out=tmp_path, insertion_depths=(0.13,), experiments=("insertion",)
    )
    rows = out["rows"]
    assert [r["variant"] for r in rows] == list(VARIANTS)
    const = rows[0]
    # the constant variant is the experiment's own execution (seed 0, 13 cm): same numbers
    from sim.insertion.demonstrator import record_library
    from sim.insertion.experiment import ExperimentConfig
    from sim.insertion.runs import run_one
    from sim.insertion.variance import fit_skill_models

    lib = record_library("lwr4", "round", [0.16, 0.12, 0.08], seed=0)
    mv, model = fit_skill_models(lib)
    ref = run_one(
        "lwr4", "round", 0.13, "lwr", "cartesian_admittance", mv, model, ExperimentConfig()
    )
    assert const["force_rmse_N"] == pytest.approx(ref.force_rmse(), rel=1e-12)
    assert const["relative_duration"] == pytest.approx(ref.relative_duration, rel=1e-12)
    (s_const, *_) = out["summary"]
    assert s_const["n_seeds"] == 1 and s_const["force_rmse_N_lo"] == s_const["force_rmse_N_mean"]
    for name in ("variance_runs.csv", "variance_summary.md", "variance_comparison.png"):
        assert (tmp_path / name).is_file()
    std = lambda s: np.ones((np.size(s), 6)) if np.ndim(s) else np.ones(6)  # noqa: E731
    assert variant_adapter("lwr4", "deadband", std).deadband_k == 1.0
    np.testing.assert_allclose(variant_adapter("lwr4", "inverse", std).sigma_ref, 1.0)
    with pytest.raises(ValueError, match="variant"):
        variant_adapter("lwr4", "quadratic", std)
    with pytest.raises(ValueError, match="experiments"):
        run_variance_comparison(seeds=1, out=None, experiments=("welding",))


def test_pushing_variance_small_run():
    from sim.pushing.demonstrator import build_pushing_skill, execute_push, make_env
    from sim.pushing.experiment import calibrated_gain
    from sim.pushing.tables import run_metrics
    from sim.pushing.variance import run_pushing_variance

    rows = run_pushing_variance([0], variants=("constant", "mahalanobis"), n_jobs=1)
    assert [(r["condition"], r["variant"]) for r in rows] == [
        ("default", "constant"),
        ("default", "mahalanobis"),
        ("misplaced", "constant"),
        ("misplaced", "mahalanobis"),
    ]
    for r in rows:
        assert np.isfinite(r["final_pos_error_cm"]) and not r["stopped"]
    # the constant variant is Table I's misplaced run with coupling (same skill, gain, seed)
    sk = build_pushing_skill("planar", seed=0)
    cp = ForceCoupling(K1=calibrated_gain(sk, "planar"), K2=1.0)
    env = make_env("planar", misplacement=0.05, seed=100)
    res = execute_push(env, sk.dmp, profile=sk.profile(), coupling=cp, self_motion=sk.self_motion())
    expected = 100 * run_metrics(res, sk)["final_pos_error_m"]
    assert rows[2]["final_pos_error_cm"] == pytest.approx(expected, rel=1e-12)
    with pytest.raises(ValueError, match="variants"):
        run_pushing_variance([0], variants=("sqrt",))
