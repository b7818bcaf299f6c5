"""InterpolatedGMRRegressor: Girgin and Ugur §II-E, §III-G (GMR outputs interpolated)."""

import io
import warnings

import joblib
import numpy as np
import pytest
from _recordings import rewrite_archive
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.model_selection import GridSearchCV, LeaveOneGroupOut, cross_val_score
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import FunctionTransformer

from asm.hmm_gmr import HMMGMRRegressor
from asm.interpolated_gmr import InterpolatedGMRRegressor
from asm.persistence import FileFormatError, load, save
from asm.table import stack_table

T = 100
S = np.linspace(0.0, 1.0, T)
NOISE = 0.02


def linear_in_condition(c, s):
    """Wrench that varies linearly with the condition c (e.g. the wrist angle, rad)."""
    return np.column_stack([(1.0 + 2.0 * c) * np.sin(np.pi * s), c - 0.5 * s])


def make(conditions, f=linear_in_condition, n_rec=3, seed=0):
    rng = np.random.default_rng(seed)
    P, Ss, Y = [], [], []
    for c in conditions:
        for _ in range(n_rec):
            P.append(np.atleast_1d(c))
            Ss.append(S)
            Y.append(f(np.atleast_1d(c)[0], S) + NOISE * rng.normal(size=(T, 2)))
    return stack_table(P, Ss, Y)


@pytest.fixture(scope="module")
def two():
    # the paper's setting: models at wrist angles 0.2 and 0.7 rad, novel one at 0.45 rad
    X, y = make([0.2, 0.7])
    return X, y, InterpolatedGMRRegressor(n_states=6).fit(X, y)


def q(c, s=S):
    return np.column_stack([np.full(len(s), c), s])


def test_submodels_and_conditions(two):
    X, y, m = two
    np.testing.assert_array_equal(m.conditions_, [[0.2], [0.7]])
    assert len(m.models_) == 2 and all(isinstance(s, HMMGMRRegressor) for s in m.models_)
    assert [s.n_recordings_ for s in m.models_] == [3, 3]
    # each sub-model is exactly an HMM-GMR fitted on that condition's recordings
    solo = HMMGMRRegressor(n_states=6).fit(X[X[:, 0] == 0.7], y[X[:, 0] == 0.7])
    np.testing.assert_allclose(m.models_[1].hmm_.means_, solo.hmm_.means_, atol=1e-12)


def test_exact_at_known_conditions(two):
    _, _, m = two
    for i, c in enumerate([0.2, 0.7]):
        mean, std = m.predict(q(c), return_std=True)
        sub_mean, sub_std = m.models_[i].predict(q(c), return_std=True)
        np.testing.assert_array_equal(mean, sub_mean)
        np.testing.assert_array_equal(std, sub_std)
        assert m.profile([c]) is m.models_[i].gmr_


def test_midpoint_lies_between_endpoints_for_monotone_data(two):
    _, _, m = two
    a, b, mid = m.predict(q(0.2)), m.predict(q(0.7)), m.predict(q(0.45))
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    assert np.all(mid >= lo - 1e-12) and np.all(mid <= hi + 1e-12)
    np.testing.assert_allclose(mid, 0.5 * (a + b), atol=1e-12)
    # a quarter of the way: weights (0.75, 0.25)
    np.testing.assert_allclose(m.predict(q(0.325)), 0.75 * a + 0.25 * b, atol=1e-12)


def test_linear_data_midpoint_close_to_truth(two):
    _, _, m = two
    rmse = np.sqrt(np.mean((m.predict(q(0.45)) - linear_in_condition(0.45, S)) ** 2, axis=0))
    assert np.all(rmse < NOISE), rmse


def test_std_and_cov_are_interpolated(two):
    _, _, m = two
    _, sa = m.models_[0].predict(q(0.2), return_std=True)
    _, sb = m.models_[1].predict(q(0.7), return_std=True)
    _, smid = m.predict(q(0.45), return_std=True)
    np.testing.assert_allclose(smid, np.sqrt(0.5 * sa**2 + 0.5 * sb**2), atol=1e-12)
    p = m.profile([0.45])
    np.testing.assert_allclose(p.std(S), smid, atol=1e-12)
    ca, cb = m.models_[0].gmr_.cov(S), m.models_[1].gmr_.cov(S)
    np.testing.assert_allclose(p.cov(S), 0.5 * (ca + cb), atol=1e-12)
    np.testing.assert_allclose(m.predict_cov(q(0.45)), 0.5 * (ca + cb), atol=1e-12)
    np.testing.assert_allclose(m.predict_cov(q(0.2)), ca, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(m.predict_cov(q(0.45))) > 0)


def test_profile_fast_path(two):
    _, _, m = two
    p = m.profile([0.45])
    assert p(0.3).shape == (2,) and p(S).shape == (T, 2)
    np.testing.assert_allclose(p(S), m.predict(q(0.45)), atol=1e-12)
    np.testing.assert_allclose(p(0.3), m.predict(q(0.45, [0.3]))[0], atol=1e-12)
    mean, std = m.profile([0.45], return_std=True)(S)
    np.testing.assert_allclose(mean, p(S), atol=1e-12)
    np.testing.assert_allclose(std, m.predict(q(0.45), return_std=True)[1], atol=1e-12)
    with pytest.raises(ValueError, match="params: expected 1 task parameter"):
        m.profile([0.4, 0.1])


def test_outside_range_error_or_clamp(two):
    X, y, m = two
    with pytest.raises(ValueError, match="outside the known conditions"):
        m.predict(q(0.8))
    with pytest.raises(ValueError, match="outside"):
        m.profile([0.1])
    c = clone(m).set_params(out_of_range="clamp").fit(X, y)
    np.testing.assert_array_equal(c.predict(q(0.9)), c.predict(q(0.7)))
    np.testing.assert_array_equal(c.predict(q(-1.0)), c.predict(q(0.2)))
    assert np.all(np.isfinite(c.predict(q(100.0))))


def test_many_conditions_use_bracketing_pair():
    X, y = make([0.0, 0.3, 1.0])
    m = InterpolatedGMRRegressor(n_states=5).fit(X, y)
    idx, w = m.interpolation_weights([0.5])
    assert idx.tolist() == [1, 2]
    np.testing.assert_allclose(w, [5 / 7, 2 / 7])
    np.testing.assert_allclose(
        m.predict(q(0.5)),
        w[0] * m.models_[1].predict(q(0.3)) + w[1] * m.models_[2].predict(q(1)),
        atol=1e-12,
    )


def test_several_parameters_inverse_distance_weighting():
    def f(c, s):  # depends on the first parameter only
        return linear_in_condition(c, s)

    conds = [[0.0, 0.0], [1.0, 0.0], [0.0, 10.0], [1.0, 10.0]]
    rng = np.random.default_rng(1)
    P, Ss, Y = [], [], []
    for c in conds:
        for _ in range(2):
            P.append(c)
            Ss.append(S)
            Y.append(f(c[0], S) + NOISE * rng.normal(size=(T, 2)))
    X, y = stack_table(P, Ss, Y)
    m = InterpolatedGMRRegressor(n_states=5).fit(X, y)
    np.testing.assert_array_equal(m.param_scale_, [1.0, 10.0])
    # exact at a known condition
    idx, w = m.interpolation_weights([1.0, 10.0])
    assert idx.tolist() == [3] and w.tolist() == [1.0]
    # query (0.25, 5): scaled distances to (0,0), (1,0), (0,10), (1,10)
    p = np.array([0.25, 5.0])
    np.testing.assert_array_equal(m.conditions_, sorted(conds))
    d = np.linalg.norm((m.conditions_ - p) / [1.0, 10.0], axis=1)
    idx, w = m.interpolation_weights(p)
    near = np.argsort(d, kind="stable")[:3]
    assert sorted(idx.tolist()) == sorted(near.tolist())
    ref = d[idx] ** -2.0
    np.testing.assert_allclose(w, ref / ref.sum())
    Xq = np.column_stack([np.tile(p, (T, 1)), S])
    expected = sum(wi * m.models_[i].predict(Xq) for i, wi in zip(idx, w, strict=True))
    np.testing.assert_allclose(m.predict(Xq), expected, atol=1e-12)
    assert np.all(np.isfinite(m.predict(Xq, return_std=True)[1]))
    with pytest.raises(ValueError, match="outside"):
        m.predict(np.column_stack([np.tile([0.5, 11.0], (T, 1)), S]))


def test_mixed_query_rows(two):
    _, _, m = two
    Xq = np.vstack([q(0.2, [0.1, 0.5]), q(0.45, [0.5]), q(0.7, [0.9])])
    out = m.predict(Xq)
    np.testing.assert_allclose(out[:2], m.predict(q(0.2, [0.1, 0.5])), atol=1e-12)
    np.testing.assert_allclose(out[2], m.predict(q(0.45, [0.5]))[0], atol=1e-12)
    np.testing.assert_allclose(out[3], m.predict(q(0.7, [0.9]))[0], atol=1e-12)


def test_non_contiguous_condition_rows():
    X, y = make([0.2, 0.7, 0.2], n_rec=1)
    m = InterpolatedGMRRegressor(n_states=5).fit(X, y)
    assert m.conditions_.ravel().tolist() == [0.2, 0.7]
    assert [s.n_recordings_ for s in m.models_] == [2, 1]


def test_bad_input_and_parameters(two):
    X, y, m = two
    with pytest.raises(ValueError, match=">= 2 distinct task conditions"):
        InterpolatedGMRRegressor(n_states=3).fit(X[X[:, 0] == 0.2], y[X[:, 0] == 0.2])
    with pytest.raises(ValueError, match="feature"):
        InterpolatedGMRRegressor(n_states=3).fit(X[:, -1:], y)
    few = np.r_[0:5, 300:600]  # 5 samples at 0.2 rad, 3 recordings at 0.7 rad
    with pytest.raises(ValueError, match=r"at task parameters \[0.2\]: n_states"):
        InterpolatedGMRRegressor(n_states=6).fit(X[few], y[few])
    with pytest.raises(ValueError, match="progress"):
        InterpolatedGMRRegressor(n_states=3).fit(np.column_stack([X[:, 0], 2 * X[:, 1]]), y)
    with pytest.raises(ValueError, match="NaN"):
        m.predict([[np.nan, 0.5]])
    with pytest.raises(ValueError, match="features"):
        m.predict([[0.3, 0.2, 0.5]])
    with pytest.raises(NotFittedError):
        InterpolatedGMRRegressor().predict(q(0.3))
    with pytest.raises(NotFittedError):
        InterpolatedGMRRegressor().profile([0.3])
    for kw, name in [
        ({"out_of_range": "extrapolate"}, "out_of_range"),
        ({"n_neighbors": 0}, "n_neighbors"),
        ({"power": -1.0}, "power"),
        ({"n_states": 0}, "n_states"),
        ({"reg_covar": -1.0}, "reg_covar"),
    ]:
        with pytest.raises(ValueError, match=name):
            InterpolatedGMRRegressor(**kw).fit(X, y)


def test_save_load_and_joblib(two, tmp_path):
    _, _, m = two
    save(m, tmp_path / "interp.npz")
    back = load(tmp_path / "interp.npz")
    np.testing.assert_array_equal(back.conditions_, m.conditions_)
    for c in (0.2, 0.33, 0.7):
        a, sa = m.predict(q(c), return_std=True)
        b, sb = back.predict(q(c), return_std=True)
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(sa, sb)
    buf = io.BytesIO()
    joblib.dump(m, buf)
    buf.seek(0)
    np.testing.assert_array_equal(joblib.load(buf).predict(q(0.45)), m.predict(q(0.45)))
    # a file whose second model's arrays are gone is refused, through asm's own loader
    bad = tmp_path / "bad.npz"
    bad.write_bytes((tmp_path / "interp.npz").read_bytes())
    rewrite_archive(bad, None, lambda a: [a.pop(k) for k in list(a) if k.startswith("model1/")])
    with pytest.raises(FileFormatError, match="archive lacks"):
        load(bad)


def test_sklearn_integration_leave_one_condition_out():
    conds = [0.1, 0.3, 0.5, 0.7, 0.9]
    X, y = make(conds, n_rec=2)
    groups = X[:, 0]
    est = InterpolatedGMRRegressor(n_states=5, out_of_range="clamp")
    assert clone(est).get_params() == est.get_params()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no fit fails silently into a NaN score
        scores = cross_val_score(est, X, y, groups=groups, cv=LeaveOneGroupOut())
    assert scores.shape == (5,) and np.all(np.isfinite(scores))
    # interior held-out conditions are predicted well by interpolation
    assert np.all(scores[1:4] > 0.95), scores
    pipe = Pipeline([("id", FunctionTransformer()), ("m", clone(est))]).fit(X, y)
    np.testing.assert_allclose(pipe.predict(q(0.4)), clone(est).fit(X, y).predict(q(0.4)))
    grid = GridSearchCV(est, {"n_states": [1, 5]}, cv=LeaveOneGroupOut(), error_score="raise").fit(
        X, y, groups=groups
    )
    assert grid.best_params_["n_states"] == 5


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    c=st.lists(st.floats(-5, 5), min_size=2, max_size=3, unique=True),
    n=st.integers(6, 20),
    seed=st.integers(0, 2**16),
    query=st.floats(-10, 10),
)
def test_property_finite_valid_input_gives_finite_output(c, n, seed, query):
    rng = np.random.default_rng(seed)
    P = [[ci] for ci in c]
    Ss = [np.sort(rng.uniform(0, 1, n)) for _ in c]
    Y = [rng.normal(size=(n, 2)) * 10.0 ** rng.integers(-3, 4) for _ in c]
    X, y = stack_table(P, Ss, Y)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = InterpolatedGMRRegressor(n_states=2, n_iter=10, out_of_range="clamp").fit(X, y)
    Xq = np.column_stack([np.full(7, query), np.linspace(0, 1, 7)])
    mean, std = m.predict(Xq, return_std=True)
    assert np.all(np.isfinite(mean)) and np.all(np.isfinite(std))
    assert np.all(np.isfinite(m.profile([query])(0.5)))


def test_leave_one_out_with_out_of_range_raise_gives_nan_at_the_ends():
    X, y = make([0.1, 0.5, 0.9], n_rec=1)
    est = InterpolatedGMRRegressor(n_states=4)
    with pytest.warns(UserWarning, match="outside the known conditions"):
        scores = cross_val_score(est, X, y, groups=X[:, 0], cv=LeaveOneGroupOut())
    assert np.isnan(scores[0]) and np.isnan(scores[2]) and scores[1] > 0.9
