"""LWR-RBF sensory model (Kramberger et al. 2016, eqs. 4-13): known answers, protocol, bad input."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from sklearn.exceptions import NotFittedError
from sklearn.model_selection import GridSearchCV, LeaveOneGroupOut, cross_val_score

from asm.baselines import NearestDemoRegressor
from asm.kernels import auto_bandwidth, lwr_weights, lwr_weights_1d, scaled_distance, tricube
from asm.lwr_rbf import (
    LWRRBFRegressor,
    RBFEncodingWarning,
    encode_profile,
    phase_rbf_basis,
    phase_rbf_design,
    rbf_profile,
)
from asm.model_selection import (
    PAPER_EVALUATION_DEPTHS,
    PAPER_LIBRARY_DEPTHS,
    HeldOutConditions,
    condition_groups,
    held_out_rmse,
)
from asm.synthetic import make_insertion_like_library
from asm.table import stack_table

ALPHA = np.log(100.0)


def linear_in_depth(h, s):
    """A wrench that is linear in the depth h (m) for every s, smooth in s."""
    s = np.asarray(s, dtype=float)
    a = np.column_stack(
        [np.sin(2 * np.pi * s), -3 + 0 * s, np.cos(3 * s), s**2, 1 + 0 * s, np.exp(-s)]
    )
    b = np.column_stack(
        [10 * s, -50 * s**2, 1 + 0 * s, s, 0 * s, 20 * np.exp(-(((s - 0.5) / 0.1) ** 2))]
    )
    return a + h * b


def library(f, depths, n=300, jitter=0):
    X, y, _ = make_insertion_like_library(
        depths, n_samples=n, length_jitter=jitter, wrench=f, random_state=0
    )
    return X, y


def encoded_truth(model, f, h, s):
    """The RBF encoding (eq. 11) of the true profile at depth h, evaluated at s."""
    s_fit = np.linspace(0, 1, 300)
    V, _, _ = encode_profile(s_fit, f(h, s_fit), model.centers_, model.widths_, ALPHA)
    return phase_rbf_design(s, model.centers_, model.widths_, ALPHA) @ V


# ----------------------------------------------------------------------------- kernel
def test_tricube_closed_form():
    d = np.array([0.0, 0.5, -0.5, 0.999, 1.0, 1.5, -3.0])
    expected = np.array([1.0, 0.875**3, 0.875**3, (1 - 0.999**3) ** 3, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(tricube(d), expected, rtol=1e-14, atol=0)


def test_scaled_distance_per_parameter():
    q = np.array([0.1, 0.5])
    S = np.array([[0.1, 0.5], [0.13, 0.5], [0.1, 0.3], [0.13, 0.9]])
    d = scaled_distance(q, S, [0.03, 0.2])
    np.testing.assert_allclose(d, [0.0, 1.0, 1.0, np.sqrt(1 + 4)], rtol=1e-12)
    with pytest.raises(ValueError, match="scale"):
        scaled_distance(q, S, [0.03, -1.0])
    with pytest.raises(ValueError, match="query"):
        scaled_distance([0.1], S, 1.0)


@pytest.mark.parametrize("n_params", [1, 2, 3])
def test_local_linear_weights_reproduce_linear_functions(n_params):
    rng = np.random.default_rng(n_params)
    S = rng.uniform(0, 1, (30, n_params))
    coef = rng.normal(size=n_params)
    vals = 0.7 + S @ coef
    bw = np.full(n_params, 0.6)
    for _ in range(10):
        q = rng.uniform(0.3, 0.7, n_params)
        w = lwr_weights(q, S, bw, degree=1)
        assert abs(w.sum() - 1) < 1e-12
        assert abs(w @ vals - (0.7 + q @ coef)) < 1e-10
        w0 = lwr_weights(q, S, bw, degree=0)
        K = tricube(scaled_distance(q, S, bw))
        np.testing.assert_allclose(w0, K / K.sum(), rtol=1e-12)


def test_lwr_weights_out_of_range_and_unsupported_directions():
    S = np.array([[0.0], [1.0], [2.0]])
    with pytest.raises(ValueError, match="out_of_range='nearest'"):
        lwr_weights(np.array([5.0]), S, np.array([1.0]))
    w = lwr_weights(np.array([5.0]), S, np.array([1.0]), out_of_range="nearest")
    np.testing.assert_array_equal(w, [0, 0, 1])
    # one active example: the slope is unsupported -> constant model (no LinAlgError)
    w = lwr_weights(np.array([2.5]), S, np.array([0.9]))
    np.testing.assert_array_equal(w, [0, 0, 1])
    # all examples at the same parameters (three pushes at one position)
    same = np.zeros((3, 1))
    np.testing.assert_allclose(lwr_weights(np.array([0.2]), same, np.array([1.0])), [1 / 3] * 3)


def test_plain_python_weights_equal_the_numpy_ones():
    rng = np.random.default_rng(7)
    for trial in range(200):
        S = rng.choice([0.0, 0.02, 0.04, 0.06, 0.1], size=rng.integers(1, 8))[:, None]
        q = float(rng.uniform(-0.05, 0.15))
        bw = float(rng.choice([0.005, 0.03, 0.1, np.inf]))
        for degree in (0, 1):
            ref = lwr_weights(
                np.array([q]), S, np.array([bw]), degree=degree, out_of_range="nearest"
            )
            fast = lwr_weights_1d(q, S[:, 0].tolist(), 1.0 / bw, degree, "nearest")
            np.testing.assert_allclose(fast, ref, rtol=1e-12, atol=1e-14, err_msg=str(trial))
    with pytest.raises(ValueError, match="out_of_range"):
        lwr_weights_1d(1.0, [0.0, 0.1], 1.0 / 0.05)


def test_auto_bandwidth_covers_the_widest_gap():
    S = np.array([[0.0, 5.0], [0.1, 5.0], [0.4, 5.0]])
    bw = auto_bandwidth(S)
    assert bw[0] == pytest.approx(1.5 * 0.3) and np.isinf(bw[1])


# ----------------------------------------------------------------------------- encoding
def test_pseudo_inverse_recovers_weights_in_the_rbf_span():
    c, h = phase_rbf_basis(20, ALPHA)
    s = np.linspace(0, 1, 400)
    V = np.random.default_rng(0).normal(size=(20, 3))
    f = phase_rbf_design(s, c, h, ALPHA) @ V
    W, rank, rmse = encode_profile(s, f, c, h, ALPHA)
    assert rank == 20
    np.testing.assert_allclose(W, V, atol=1e-6)
    assert rmse.max() < 1e-9


def test_rbf_profile_is_eq4_for_scalars_and_arrays():
    c, h = phase_rbf_basis(30, ALPHA)
    V = np.random.default_rng(1).normal(size=(30, 6))
    p = rbf_profile(V, c, h, ALPHA)
    s = np.linspace(0, 1, 101)
    x = np.exp(-ALPHA * s)
    psi = np.exp(-h * (x[:, None] - c) ** 2)
    direct = (psi @ V) / psi.sum(1, keepdims=True) * x[:, None]  # eq. 4 written out
    np.testing.assert_allclose(p(s), direct, rtol=1e-9, atol=1e-12)
    assert p(0.37).shape == (6,)
    np.testing.assert_allclose(p(0.37), p(np.array([0.37]))[0], rtol=1e-12)
    np.testing.assert_allclose(p(np.float64(0.2)), p(np.array(0.2)), rtol=1e-12)


# ----------------------------------------------------------------------------- known answers
def test_recovers_unseen_depths_within_encoding_error_and_nearest_does_not():
    X, y = library(linear_in_depth, PAPER_LIBRARY_DEPTHS)
    lwr = LWRRBFRegressor().fit(X, y)
    nn = NearestDemoRegressor().fit(X, y)
    s = np.linspace(0, 1, 300)
    for h in PAPER_EVALUATION_DEPTHS:
        truth = linear_in_depth(h, s)
        pred = lwr.profile([h])(s)
        # equal to the RBF encoding of the true profile at the unseen depth ...
        np.testing.assert_allclose(pred, encoded_truth(lwr, linear_in_depth, h, s), atol=1e-8)
        # ... so its error is the encoding error, far below the nearest demonstration's
        err = np.sqrt(np.mean((pred - truth) ** 2, axis=0))
        enc = np.sqrt(np.mean((encoded_truth(lwr, linear_in_depth, h, s) - truth) ** 2, axis=0))
        np.testing.assert_allclose(err, enc, rtol=1e-6, atol=1e-10)
        err_nn = np.sqrt(np.mean((nn.profile([h])(s) - truth) ** 2))
        assert np.sqrt(np.mean(err**2)) < 0.05 * err_nn


def test_bandwidth_covering_two_neighbours_reproduces_linear_function_exactly():
    X, y = library(linear_in_depth, PAPER_LIBRARY_DEPTHS)
    s = np.linspace(0, 1, 200)
    # the neighbours of an evaluation depth lie 1 cm away; the next ones 3 cm away
    model = LWRRBFRegressor(bandwidth=0.025).fit(X, y)
    for h in PAPER_EVALUATION_DEPTHS:
        w = model.kernel_weights([h])
        assert np.count_nonzero(w) == 2
        np.testing.assert_allclose(
            model.profile([h])(s), encoded_truth(model, linear_in_depth, h, s), atol=1e-6
        )
    # also off the midpoints, where locally constant regression would be biased
    h = 0.1234
    exact = encoded_truth(model, linear_in_depth, h, s)
    np.testing.assert_allclose(model.profile([h])(s), exact, atol=1e-6)
    const = LWRRBFRegressor(bandwidth=0.025, degree=0).fit(X, y)
    assert np.abs(const.profile([h])(s) - exact).max() > 1e-3


def test_profile_solver_is_eq12_literally():
    X, y = library(linear_in_depth, PAPER_LIBRARY_DEPTHS, n=80, jitter=30)
    model = LWRRBFRegressor(n_basis=20, degree=0, solver="profile", bandwidth=0.05).fit(X, y)
    h = 0.117
    K = tricube(np.abs(model.supports_[:, 0] - h) / 0.05)
    rows, rhs = [], []
    for k, (a, b) in zip(K, _bounds(X), strict=True):
        Phi = phase_rbf_design(X[a:b, 1], model.centers_, model.widths_, ALPHA)
        rows.append(np.sqrt(k) * Phi)
        rhs.append(np.sqrt(k) * y[a:b])
    v = np.linalg.lstsq(np.vstack(rows), np.vstack(rhs), rcond=None)[0]
    np.testing.assert_allclose(model.generalize([h]), v, rtol=1e-6, atol=1e-6 * np.abs(v).max())


def test_profile_and_weights_solvers_agree_on_a_common_grid():
    X, y = library(linear_in_depth, PAPER_LIBRARY_DEPTHS, n=120)
    for degree in (0, 1):
        a = LWRRBFRegressor(n_basis=20, degree=degree).fit(X, y)
        b = LWRRBFRegressor(n_basis=20, degree=degree, solver="profile").fit(X, y)
        for h in (0.05, 0.101, 0.155):
            np.testing.assert_allclose(
                a.generalize([h]), b.generalize([h]), atol=1e-7 * np.abs(a.weights_).max()
            )


def test_two_task_parameters_with_per_parameter_bandwidth():
    def f(p, s):
        depth, angle = p
        return np.column_stack([2 + 30 * depth * s + 4 * angle, np.sin(3 * s) * (1 + angle)])

    P, S, Y = [], [], []
    for depth in (0.04, 0.08, 0.12):
        for angle in (-0.2, 0.0, 0.2):
            s = np.linspace(0, 1, 150)
            P.append([depth, angle])
            S.append(s)
            Y.append(f((depth, angle), s))
    X, y = stack_table(P, S, Y)
    model = LWRRBFRegressor(n_basis=25, bandwidth=[0.06, 0.3]).fit(X, y)
    s = np.linspace(0, 1, 150)
    for q in ([0.06, 0.1], [0.1, -0.1], [0.07, 0.05]):
        V, _, _ = encode_profile(s, f(q, s), model.centers_, model.widths_, ALPHA)
        np.testing.assert_allclose(
            model.profile(q)(s),
            phase_rbf_design(s, model.centers_, model.widths_, ALPHA) @ V,
            atol=1e-8,
        )
    with pytest.raises(ValueError, match="bandwidth"):
        LWRRBFRegressor(bandwidth=[0.1, 0.2, 0.3]).fit(X, y)


# ----------------------------------------------------------------------------- protocol
def test_paper_protocol_lwr_beats_nearest_by_half():
    depths = np.concatenate([PAPER_LIBRARY_DEPTHS, PAPER_EVALUATION_DEPTHS])
    X, y, g = make_insertion_like_library(depths, noise=0.05, length_jitter=20, random_state=3)
    split = HeldOutConditions()
    lwr = held_out_rmse(LWRRBFRegressor(), X, y, cv=split)
    nn = held_out_rmse(NearestDemoRegressor(), X, y, cv=split)
    assert sorted(lwr) == pytest.approx(sorted(PAPER_EVALUATION_DEPTHS))
    rmse_lwr = np.sqrt(np.mean(np.square(list(lwr.values()))))
    rmse_nn = np.sqrt(np.mean(np.square(list(nn.values()))))
    assert rmse_lwr <= 0.5 * rmse_nn
    # the same through scikit-learn
    scores = cross_val_score(
        LWRRBFRegressor(), X, y, groups=g, cv=split, scoring="neg_root_mean_squared_error"
    )
    assert scores.shape == (1,) and -scores[0] <= 0.5 * rmse_nn


@pytest.mark.slow
def test_leave_one_depth_out_and_grid_search_choose_a_bandwidth():
    X, y, g = make_insertion_like_library(noise=0.05, random_state=4)
    np.testing.assert_array_equal(condition_groups(X), g)
    scores = cross_val_score(
        LWRRBFRegressor(out_of_range="nearest"),
        X,
        y,
        groups=g,
        cv=LeaveOneGroupOut(),
        scoring="neg_root_mean_squared_error",
    )
    assert scores.shape == (7,) and np.all(np.isfinite(scores))
    grid = [0.01, 0.03, 0.05, 0.08, 1.0]
    search = GridSearchCV(
        LWRRBFRegressor(out_of_range="nearest"),
        {"bandwidth": grid},
        cv=LeaveOneGroupOut(),
        scoring="neg_root_mean_squared_error",
    ).fit(X, y, groups=g)
    # 0.01 and 0.03 cannot extrapolate to the held-out end depths (one neighbour in range),
    # 1.0 is a global linear fit biased by the curvature in depth
    assert search.best_params_["bandwidth"] in (0.05, 0.08)
    means = dict(zip(grid, search.cv_results_["mean_test_score"], strict=True))
    assert means[search.best_params_["bandwidth"]] > max(means[0.01], means[1.0])


# ----------------------------------------------------------------------------- degenerate
def test_constant_channel_flat_pre_contact_and_duplicates():
    def f(h, s):
        contact = np.clip((s - 0.3) / 0.7, 0, None)
        return np.column_stack([np.full_like(s, 4.0), -20 * h * contact**2])

    P, S, Y = [], [], []
    for h in (0.05, 0.05, 0.05, 0.09, 0.13):  # three recordings at the same depth
        s = np.linspace(0, 1, 120)
        P.append([h])
        S.append(s)
        Y.append(f(h, s))
    X, y = stack_table(P, S, Y)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model = LWRRBFRegressor(n_basis=30).fit(X, y)
    assert model.n_recordings_ == 5
    s = np.linspace(0, 1, 50)
    for h in (0.05, 0.07, 0.11):
        pred = model.profile([h])(s)
        assert np.all(np.isfinite(pred))
        np.testing.assert_allclose(pred[:, 0], 4.0, atol=0.05)
        np.testing.assert_allclose(pred[:, 1], f(h, s)[:, 1], atol=0.05)


def test_single_recording_warns_and_returns_its_profile():
    X, y = library(linear_in_depth, [0.1], n=200)
    with pytest.warns(RBFEncodingWarning, match="single task condition"):
        model = LWRRBFRegressor().fit(X, y)
    s = np.linspace(0, 1, 30)
    for h in (0.1, 0.02, 0.5):
        np.testing.assert_allclose(model.profile([h])(s), model.profile([0.1])(s))


def test_short_or_partial_recording_warns_without_nan():
    s_short = np.linspace(0, 1, 10)
    s_part = np.linspace(0, 0.4, 100)
    X, y = stack_table(
        [[0.1], [0.2]],
        [s_short, s_part],
        [linear_in_depth(0.1, s_short), linear_in_depth(0.2, s_part)],
    )
    with pytest.warns(RBFEncodingWarning, match="determines only"):
        model = LWRRBFRegressor().fit(X, y)
    assert np.all(
        np.isfinite(model.predict(np.column_stack([np.full(50, 0.15), np.linspace(0, 1, 50)])))
    )


def test_out_of_range_query_raises_or_uses_nearest():
    X, y = library(linear_in_depth, PAPER_LIBRARY_DEPTHS, n=100)
    model = LWRRBFRegressor(bandwidth=0.03).fit(X, y)
    with pytest.raises(ValueError, match=r"params: the query \[0.3\]"):
        model.profile([0.3])
    with pytest.raises(ValueError, match="outside the kernel support"):
        model.predict([[0.3, 0.5]])
    near = LWRRBFRegressor(bandwidth=0.03, out_of_range="nearest").fit(X, y)
    np.testing.assert_allclose(near.generalize([0.3]), near.weights_[0])  # 16 cm is nearest
    assert np.all(np.isfinite(near.profile([-5.0])(np.linspace(0, 1, 20))))


# ----------------------------------------------------------------------------- bad input
@pytest.fixture(scope="module")
def small():
    return library(linear_in_depth, [0.04, 0.08, 0.12], n=60)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"n_basis": 0}, "n_basis"),
        ({"n_basis": 2.5}, "n_basis"),
        ({"bandwidth": -0.1}, "bandwidth"),
        ({"bandwidth": "wide"}, "bandwidth"),
        ({"bandwidth": np.nan}, "bandwidth"),
        ({"degree": 2}, "degree"),
        ({"alpha_x": 0.0}, "alpha_x"),
        ({"overlap": 1.0}, "overlap"),
        ({"solver": "exact"}, "solver"),
        ({"out_of_range": "clip"}, "out_of_range"),
        ({"rcond": 2.0}, "rcond"),
    ],
)
def test_invalid_hyper_parameters_are_named(small, kwargs, name):
    X, y = small
    with pytest.raises(ValueError, match=name):
        LWRRBFRegressor(**kwargs).fit(X, y)


def test_bad_tables_are_named(small):
    X, y = small
    m = LWRRBFRegressor(n_basis=10)
    Xn = X.copy()
    Xn[5, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        m.fit(Xn, y)
    yi = y.copy()
    yi[3, 2] = np.inf
    with pytest.raises(ValueError, match=r"infinity|inf"):
        m.fit(X, yi)
    with pytest.raises(ValueError, match="0 sample"):
        m.fit(np.empty((0, 2)), np.empty((0, 6)))
    Xs = X.copy()
    Xs[10, 1] = 1.5
    with pytest.raises(ValueError, match=r"progress must lie in \[0, 1\]"):
        m.fit(Xs, y)
    Xb = X.copy()
    Xb[[20, 21]] = Xb[[21, 20]]  # s goes back for one sample inside a recording
    Xb[21, 0] = 0.05  # ...and the parameters change right after it: a one-row recording
    with pytest.raises(ValueError, match="went backwards"):
        m.fit(Xb, y)
    with pytest.raises(ValueError, match="y"):
        m.fit(X, y[:-1])
    m.fit(X, y)
    with pytest.raises(ValueError, match="features"):
        m.predict(np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r"progress must lie in \[0, 1\]"):
        m.predict([[0.1, -0.2]])
    with pytest.raises(ValueError, match="params"):
        m.profile([0.1, 0.2])
    with pytest.raises(ValueError, match="params"):
        m.profile([np.nan])


def test_unfitted_model_raises_not_fitted():
    m = LWRRBFRegressor()
    for call in (
        lambda: m.predict([[0.1, 0.5]]),
        lambda: m.profile([0.1]),
        lambda: m.generalize([0.1]),
    ):
        with pytest.raises(NotFittedError):
            call()


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    depths=st.lists(st.floats(0.0, 0.3, allow_nan=False), min_size=1, max_size=5),
    lengths=st.lists(st.integers(2, 40), min_size=5, max_size=5),
    scale=st.floats(1e-3, 1e3),
    seed=st.integers(0, 2**16),
    query=st.floats(-1.0, 1.0),
    degree=st.sampled_from([0, 1]),
    solver=st.sampled_from(["weights", "profile"]),
)
def test_finite_valid_input_gives_finite_output(
    depths, lengths, scale, seed, query, degree, solver
):
    # valid: distinct depths at least 1 / MAGNITUDE_MAX apart (closer ones are refused by name,
    # see test_depths_closer_than_the_bound_are_refused_by_name)
    assume(np.all(np.diff(np.unique(depths)) >= 1e-149))
    rng = np.random.default_rng(seed)
    P, S, Y = [], [], []
    for h, n in zip(depths, lengths, strict=False):
        P.append([h])
        S.append(np.sort(rng.uniform(0, 1, n)))
        Y.append(scale * rng.normal(size=(n, 6)))
    X, y = stack_table(P, S, Y)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RBFEncodingWarning)
        model = LWRRBFRegressor(
            n_basis=8, degree=degree, solver=solver, out_of_range="nearest"
        ).fit(X, y)
    s = np.linspace(0, 1, 11)
    out = model.profile([query])(s)
    assert out.shape == (11, 6) and np.all(np.isfinite(out))
    assert np.all(np.isfinite(model.predict(np.column_stack([np.full(11, query), s]))))


def test_depths_closer_than_the_bound_are_refused_by_name():
    X, y = stack_table([[0.0], [4.8e-175]], [np.linspace(0, 1, 5)] * 2, [np.ones((5, 6))] * 2)
    with pytest.raises(ValueError, match="bandwidth: expected length scales of at least 1e-150"):
        LWRRBFRegressor(n_basis=8).fit(X, y)


def _bounds(X):
    from asm.table import recording_bounds

    return recording_bounds(X)


def test_protocol_figure_shows_the_held_out_rmse(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from asm.model_selection import plot_held_out

    depths = np.concatenate([PAPER_LIBRARY_DEPTHS, PAPER_EVALUATION_DEPTHS])
    X, y, _ = make_insertion_like_library(depths, n_samples=80)
    models = {"LWR-RBF": LWRRBFRegressor(n_basis=20), "nearest": NearestDemoRegressor()}
    fig = plot_held_out(models, X, y, cv=HeldOutConditions(), show_condition=0.11)
    fig.savefig(tmp_path / "protocol.png")
    ax_p, ax_e = fig.axes
    assert [ln.get_label() for ln in ax_e.lines] == ["LWR-RBF", "nearest"]
    expected = held_out_rmse(NearestDemoRegressor(), X, y, cv=HeldOutConditions())
    np.testing.assert_allclose(ax_e.lines[1].get_ydata(), [expected[k] for k in sorted(expected)])
    assert len(ax_p.lines) == 3 and (tmp_path / "protocol.png").stat().st_size > 0
    with pytest.raises(ValueError, match="show_condition"):
        plot_held_out(models, X, y, cv=HeldOutConditions(), show_condition=0.16)


# ------------------------------------------------------------------ recordings cut by a splitter
def test_kfold_cut_recordings_stay_bounded_and_the_warning_names_the_recording():
    """KFold cuts recordings mid-way: predictions bounded, the warning says what to do."""
    from sklearn.model_selection import KFold, cross_val_predict

    from asm.model_selection import RecordingSplitWarning

    X, y, _ = make_insertion_like_library()  # 7 depths x 200 rows, |y| <= 26.0 N
    with pytest.warns(RBFEncodingWarning) as record:
        pred = cross_val_predict(LWRRBFRegressor(), X, y, cv=KFold(5))
    assert np.abs(pred).max() <= 1.5 * np.abs(y).max()
    text = [str(w.message) for w in record]
    # fold 1 trains on rows 280.. : the 0.14 m recording starts at s = 80/199 = 0.402
    first = next(t for t in text if t.startswith("recording 0 "))
    assert "task parameters [0.14]" in first and "s in [0.402, 1]" in first
    assert "groups=" in first and "LeaveOneGroupOut" in first and "GroupKFold" in first
    # and the base names the splitter: the 0.14 m recording of fold 1 is recording 0 there
    split = [str(w.message) for w in record if isinstance(w.message, RecordingSplitWarning)]
    assert any("recordings 0)" in t for t in split)
    # the former minimum-norm rule (gap_ridge=0) explodes on the same folds
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RBFEncodingWarning)
        warnings.simplefilter("ignore", RecordingSplitWarning)
        raw = cross_val_predict(LWRRBFRegressor(gap_ridge=0), X, y, cv=KFold(5))
    assert np.abs(raw).max() > 100 * np.abs(y).max()


@pytest.mark.parametrize("solver", ["weights", "profile"])
def test_fully_covered_fit_is_untouched_by_the_gap_regularisation(solver):
    X, y = library(linear_in_depth, PAPER_LIBRARY_DEPTHS, n=150, jitter=20)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RBFEncodingWarning)  # no warning on covered data
        a = LWRRBFRegressor(solver=solver).fit(X, y)
    b = LWRRBFRegressor(solver=solver, gap_ridge=0).fit(X, y)
    np.testing.assert_array_equal(a.weights_, b.weights_)
    q = np.column_stack([np.full(40, 0.11), np.linspace(0, 1, 40)])
    np.testing.assert_array_equal(a.predict(q), b.predict(q))


def test_uncovered_stretch_is_continued_at_the_edge_value():
    """A recording over s in [0.5, 1] of a constant 5 N: held near 5 N over [0, 0.5]."""
    s = np.linspace(0.5, 1, 100)
    X, y = stack_table([[0.1]], [s], [np.full((100, 1), 5.0)])
    with pytest.warns(RBFEncodingWarning, match=r"s in \[0.5, 1\]"):
        model = LWRRBFRegressor(n_basis=20).fit(X, y)
    out = model.profile([0.1])(np.linspace(0, 0.5, 26))
    assert np.all(np.abs(out - 5.0) < 1.5)
    with pytest.raises(ValueError, match="gap_ridge"):
        LWRRBFRegressor(gap_ridge=-1.0).fit(X, y)
