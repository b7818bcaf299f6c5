"""HMMGMRRegressor: Girgin and Ugur §II-C/D (HMM + GMR over the progress), known answers."""

import io
import warnings

import joblib
import numpy as np
import pytest
from _recordings import rewrite_archive
from gmr import GMM
from hmmlearn.hmm import GaussianHMM
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sklearn.base import clone
from sklearn.exceptions import ConvergenceWarning, NotFittedError
from sklearn.model_selection import GridSearchCV, LeaveOneGroupOut, cross_val_score
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import FunctionTransformer

from asm.gmr import GaussianMixtureRegression
from asm.hmm_gmr import HMMGMRRegressor
from asm.persistence import FileFormatError, load, save
from asm.table import stack_table

T = 120
NOISE = 0.05
S = np.linspace(0.0, 1.0, T)


def truth(s):
    return np.column_stack([np.sin(2 * np.pi * s), 0.5 * np.cos(np.pi * s) + s])


def make_table(n_rec=3, seed=0, params=None):
    rng = np.random.default_rng(seed)
    ys = [truth(S) + NOISE * rng.normal(size=(T, 2)) for _ in range(n_rec)]
    p = [[] for _ in range(n_rec)] if params is None else params
    return stack_table(p, [S] * n_rec, ys)


@pytest.fixture(scope="module")
def data():
    return make_table()


@pytest.fixture(scope="module")
def fitted(data):
    X, y = data
    return HMMGMRRegressor(n_states=8, random_state=0).fit(X, y)


def test_predictions_equal_closed_form_gmr_of_own_parameters(fitted):
    hmm = fitted.hmm_
    assert isinstance(hmm, GaussianHMM)
    assert hmm.means_.shape == (8, 3) and hmm.covars_.shape == (8, 3, 3)
    s = np.linspace(0, 1, 57)
    mean, std = fitted.predict(s[:, None], return_std=True)
    # peer library, same mixture parameters
    peer = GMM(n_components=8, priors=fitted.weights_, means=hmm.means_, covariances=hmm.covars_)
    np.testing.assert_allclose(mean, peer.predict([0], s[:, None]), rtol=0, atol=1e-9)
    # our own closed form (eqs. 8-9 + conditional covariance)
    g = GaussianMixtureRegression(fitted.weights_, hmm.means_, hmm.covars_, [0])
    ref_mean, ref_cov = g.predict(s[:, None], return_cov=True)
    np.testing.assert_allclose(mean, ref_mean, atol=1e-12)
    np.testing.assert_allclose(std, np.sqrt(np.einsum("nii->ni", ref_cov)), atol=1e-12)
    # std agrees with gmr's conditional mixture (law of total covariance)
    for i in (0, 20, 56):
        cond = peer.condition([0], s[i : i + 1])
        m = cond.priors @ cond.means
        second = sum(
            w * (c + np.outer(mu, mu))
            for w, mu, c in zip(cond.priors, cond.means, cond.covariances, strict=True)
        )
        np.testing.assert_allclose(std[i], np.sqrt(np.diag(second - np.outer(m, m))), atol=1e-9)
    np.testing.assert_allclose(fitted.predict_cov(s[:, None]), ref_cov, atol=1e-12)


def test_weights_are_normalised_state_occupancies(fitted, data):
    X, y = data
    Z = np.column_stack([X[:, -1], y])
    # occupancy of the final E-step: close to the posteriors under the final parameters
    post = fitted.hmm_.predict_proba(Z, [T] * 3).sum(axis=0)
    assert fitted.weights_.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(fitted.weights_, post / post.sum(), atol=0.02)


def test_recovers_known_smooth_profile(fitted):
    rmse = np.sqrt(np.mean((fitted.predict(S[:, None]) - truth(S)) ** 2, axis=0))
    # averaging 3 noisy recordings: the model error is well below the sample noise
    assert np.all(rmse < 0.6 * NOISE), rmse
    # and the predicted std reflects the noise level (NOISE = 0.05) in the interior
    _, std = fitted.predict(S[10:-10, None], return_std=True)
    assert 0.5 * NOISE < np.median(std) < 2.5 * NOISE


def test_states_time_ordered_and_left_to_right(fitted):
    mu_s = fitted.hmm_.means_[:, 0]
    assert np.all(np.diff(mu_s) > 0)
    assert np.all(np.tril(fitted.hmm_.transmat_, -1) == 0)  # never back in time
    np.testing.assert_allclose(fitted.hmm_.transmat_.sum(axis=1), 1.0)


def test_converged_is_honest(fitted, data):
    X, y = data
    hist = fitted.log_likelihood_history_
    assert fitted.converged_
    assert fitted.n_iter_ == hist.size <= 100
    assert abs(hist[-1] - hist[-2]) < fitted.tol
    with pytest.warns(ConvergenceWarning, match="did not converge"):
        one = HMMGMRRegressor(n_states=8, n_iter=1).fit(X, y)
    assert one.converged_ is False and one.n_iter_ == 1
    with pytest.warns(ConvergenceWarning):
        few = HMMGMRRegressor(n_states=8, n_iter=2, tol=1e-12).fit(X, y)
    assert few.converged_ is False
    # a converged default fit issues no ConvergenceWarning
    with warnings.catch_warnings():
        warnings.simplefilter("error", ConvergenceWarning)
        HMMGMRRegressor(n_states=8).fit(X, y)


def test_covariances_regularised_in_every_mstep(data):
    X, y = data
    m = HMMGMRRegressor(n_states=8, reg_covar=1e-2).fit(X, y)
    scale = np.column_stack([X[:, -1], y]).std(axis=0)
    D = np.diag(1 / scale)
    for c in m.hmm_.covars_:
        # in standardised units every state covariance is at least reg_covar * I
        assert np.linalg.eigvalsh(D @ c @ D).min() >= 1e-2 * (1 - 1e-9)


def test_flat_pre_contact_segment_where_plain_hmmlearn_fails():
    # zero wrench before contact at s = 0.3, then a ramp: states on the flat part collapse
    s = np.linspace(0, 1, 200)
    y1 = np.where(s[:, None] < 0.3, 0.0, np.column_stack([5 * (s - 0.3), -2 * (s - 0.3) ** 2]))
    X, y = stack_table([[]] * 3, [s] * 3, [y1] * 3)
    Z = np.column_stack([X[:, -1], y])
    with pytest.raises(ValueError, match="positive-definite"):
        GaussianHMM(10, "full", random_state=0).fit(Z, [200] * 3)  # the known failure mode
    m = HMMGMRRegressor(n_states=10).fit(X, y)
    assert m.converged_
    mean, std = m.predict(s[:, None], return_std=True)
    assert np.all(np.isfinite(mean)) and np.all(np.isfinite(std))
    assert np.abs(mean[s < 0.25]).max() < 1e-3
    assert np.abs(mean - y1).max() < 0.05
    for c in m.hmm_.covars_:
        np.linalg.cholesky(c)  # no singular state


def test_constant_channel_warns_and_predicts_the_constant(data):
    X, y = data
    y = np.column_stack([y, np.full(len(y), 3.5)])
    with pytest.warns(UserWarning, match=r"y\[:, 2\] is constant"):
        m = HMMGMRRegressor(n_states=6).fit(X, y)
    mean, std = m.predict(S[:, None], return_std=True)
    np.testing.assert_allclose(mean[:, 2], 3.5, atol=1e-9)
    assert np.all(np.isfinite(std)) and np.all(std[:, 2] < 1e-2)


def test_more_states_than_distinct_samples():
    # 2 recordings of 12 samples taking only 3 distinct (s, y) rows
    s = np.repeat([0.0, 0.5, 1.0], 4)
    y = np.repeat([[0.0], [1.0], [0.5]], 4, axis=0)
    X, Y = stack_table([[]] * 2, [s] * 2, [y] * 2)
    with pytest.warns(UserWarning, match="distinct samples"):
        m = HMMGMRRegressor(n_states=6).fit(X, Y)
    mean, std = m.predict(np.linspace(0, 1, 11)[:, None], return_std=True)
    assert np.all(np.isfinite(mean)) and np.all(np.isfinite(std))
    np.testing.assert_allclose(m.predict([[0.0], [0.5], [1.0]])[:, 0], [0, 1, 0.5], atol=1e-6)


def test_fewer_samples_than_states_is_an_error():
    X, y = stack_table([[]], [np.linspace(0, 1, 5)], [np.zeros((5, 1))])
    with pytest.raises(ValueError, match="n_states"):
        HMMGMRRegressor(n_states=10).fit(X, y)


def test_task_parameters_only_delimit_recordings(data):
    X, y = data
    with_params = np.column_stack([np.repeat([0.1, 0.2, 0.3], T), X])
    a = HMMGMRRegressor(n_states=6).fit(X, y)
    b = HMMGMRRegressor(n_states=6).fit(with_params, y)
    assert a.n_recordings_ == b.n_recordings_ == 3
    q = np.column_stack([np.full(T, 5.0), S])
    np.testing.assert_allclose(b.predict(q), a.predict(S[:, None]), atol=1e-12)
    np.testing.assert_allclose(b.profile([5.0])(S), a.profile()(S), atol=1e-12)
    # same parameter, s restarting: still 3 recordings
    c = HMMGMRRegressor(n_states=6).fit(np.column_stack([np.zeros(3 * T), X]), y)
    assert c.n_recordings_ == 3


def test_profile_fast_path(fitted):
    p = fitted.profile()
    one = p(0.37)
    assert one.shape == (2,)
    np.testing.assert_allclose(one, fitted.predict([[0.37]])[0], atol=1e-12)
    many = p(S)
    assert many.shape == (T, 2)
    mean, std = fitted.predict(S[:, None], return_std=True)
    np.testing.assert_allclose(many, mean, atol=1e-12)
    np.testing.assert_allclose(p.std(S), std, atol=1e-12)
    np.testing.assert_allclose(np.sqrt(np.einsum("nii->ni", p.cov(S))), std, atol=1e-12)
    ms = fitted.profile(None, return_std=True)
    m1, s1 = ms(0.37)
    np.testing.assert_allclose(m1, fitted.predict([[0.37]])[0], atol=1e-12)
    np.testing.assert_allclose(s1, fitted.predict([[0.37]], return_std=True)[1][0], atol=1e-12)
    with pytest.raises(ValueError, match="params: expected 0 task parameter"):
        fitted.profile([0.1])


def test_one_dimensional_y(data):
    X, y = data
    m = HMMGMRRegressor(n_states=6).fit(X, y[:, 0])
    pred, std = m.predict(X[:T], return_std=True)
    assert pred.shape == std.shape == (T,)
    assert m.profile()(0.5).shape == (1,)


@pytest.mark.parametrize(
    ("X", "y", "match"),
    [
        (np.array([[0.0], [np.nan], [1.0]]), np.zeros((3, 1)), "NaN"),
        (np.array([[0.0], [0.5], [1.0]]), np.array([[0.0], [np.inf], [1.0]]), "infinity"),
        (np.zeros((0, 1)), np.zeros((0, 1)), "0 sample"),
        (np.array([[0.0], [0.5], [1.2]]), np.zeros((3, 1)), r"progress must lie in \[0, 1\]"),
        (np.array([[-0.1], [0.5], [1.0]]), np.zeros((3, 1)), "progress"),
        # s goes back after 2 rows and again after 1: a one-row "recording"
        (np.array([[0.0], [0.6], [0.4], [0.2], [0.5]]), np.zeros((5, 1)), "went backwards"),
        (np.zeros((3, 1)), np.zeros((4, 1)), "y: expected 3 rows to match X"),
    ],
)
def test_bad_fit_input(X, y, match):
    with pytest.raises(ValueError, match=match):
        HMMGMRRegressor(n_states=1).fit(X, y)


def test_bad_predict_input_and_unfitted(fitted):
    with pytest.raises(NotFittedError):
        HMMGMRRegressor().predict([[0.5]])
    with pytest.raises(NotFittedError):
        HMMGMRRegressor().profile()
    with pytest.raises(ValueError, match="features"):
        fitted.predict(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="progress"):
        fitted.predict([[1.5]])
    with pytest.raises(ValueError, match="NaN"):
        fitted.predict([[np.nan]])


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"n_states": 0}, "n_states"),
        ({"n_states": 2.5}, "n_states"),
        ({"covariance_type": "spherical"}, "covariance_type"),
        ({"n_iter": 0}, "n_iter"),
        ({"tol": -1.0}, "tol"),
        ({"reg_covar": 0.0}, "reg_covar"),
        ({"reg_covar": np.nan}, "reg_covar"),
    ],
)
def test_invalid_parameters(kw, name, data):
    X, y = data
    with pytest.raises(ValueError, match=name):
        HMMGMRRegressor(**kw).fit(X, y)


@pytest.mark.parametrize("covariance_type", ["diag", "tied"])
def test_other_covariance_types(covariance_type, data):
    X, y = data
    m = HMMGMRRegressor(n_states=8, covariance_type=covariance_type).fit(X, y)
    peer = GMM(8, m.weights_, m.hmm_.means_, m.hmm_.covars_)
    np.testing.assert_allclose(m.predict(S[:, None]), peer.predict([0], S[:, None]), atol=1e-9)
    assert np.all(np.isfinite(m.predict(S[:, None], return_std=True)[1]))


def test_save_load_and_joblib(fitted, tmp_path):
    path = tmp_path / "hmm_gmr.npz"
    save(fitted, path)
    back = load(path)
    assert isinstance(back.hmm_, GaussianHMM)
    for name in ("startprob_", "transmat_", "means_", "covars_"):
        np.testing.assert_array_equal(getattr(back.hmm_, name), getattr(fitted.hmm_, name))
    mean, std = fitted.predict(S[:, None], return_std=True)
    m2, s2 = back.predict(S[:, None], return_std=True)
    np.testing.assert_array_equal(m2, mean)
    np.testing.assert_array_equal(s2, std)
    assert back.converged_ == fitted.converged_ and back.get_params() == fitted.get_params()
    # the rebuilt hmmlearn object scores like the original
    Z = np.column_stack([S, truth(S)])
    assert back.hmm_.score(Z) == pytest.approx(fitted.hmm_.score(Z))
    buf = io.BytesIO()
    joblib.dump(fitted, buf)
    buf.seek(0)
    np.testing.assert_array_equal(joblib.load(buf).predict(S[:, None]), fitted.predict(S[:, None]))


def test_load_rejects_corrupt_state(fitted, tmp_path):
    good = tmp_path / "good.npz"
    save(fitted, good)

    def corrupted(edit):
        path = tmp_path / "bad.npz"
        path.write_bytes(good.read_bytes())
        rewrite_archive(path, None, edit)
        return path

    def not_positive_definite(a):
        a["covars"] = np.concatenate([-np.eye(3)[None], a["covars"][1:]])

    with pytest.raises(FileFormatError, match="positive definite"):
        load(corrupted(not_positive_definite))
    with pytest.raises(FileFormatError, match="shapes"):
        load(corrupted(lambda a: a.update(weights=a["weights"][:-1])))
    with pytest.raises(FileFormatError, match="transmat"):
        load(corrupted(lambda a: a.pop("transmat")))


def test_sklearn_integration():
    depths = [0.04, 0.06, 0.08, 0.10]
    X, y = make_table(n_rec=4, params=[[d] for d in depths])
    groups = X[:, 0]
    est = HMMGMRRegressor(n_states=5)
    c = clone(est)
    assert c.get_params() == est.get_params()
    scores = cross_val_score(est, X, y, groups=groups, cv=LeaveOneGroupOut())
    # R^2 on a held-out recording is limited by its noise (the model is the same profile)
    assert scores.shape == (4,) and np.all(scores > 0.7)
    pipe = Pipeline([("id", FunctionTransformer()), ("hmm", HMMGMRRegressor(n_states=5))])
    pipe.fit(X, y)
    np.testing.assert_allclose(pipe.predict(X), est.fit(X, y).predict(X), atol=1e-12)
    grid = GridSearchCV(
        HMMGMRRegressor(), {"n_states": [2, 6]}, cv=LeaveOneGroupOut(), error_score="raise"
    )
    grid.fit(X, y, groups=groups)
    assert grid.best_params_["n_states"] == 6  # 2 states cannot follow a full sine period


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    n=st.integers(8, 30),
    n_rec=st.integers(1, 2),
    seed=st.integers(0, 2**16),
    amplitude=st.sampled_from([1e-6, 1.0, 1e4]),
)
def test_property_finite_valid_input_gives_finite_output(n, n_rec, seed, amplitude):
    rng = np.random.default_rng(seed)
    ss = [np.sort(rng.uniform(0, 1, n)) for _ in range(n_rec)]
    ys = [amplitude * rng.normal(size=(n, 2)) for _ in range(n_rec)]
    X, y = stack_table([[]] * n_rec, ss, ys)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = HMMGMRRegressor(n_states=3, n_iter=10).fit(X, y)
    q = np.linspace(0, 1, 13)
    mean, std = m.predict(q[:, None], return_std=True)
    assert np.all(np.isfinite(mean)) and np.all(np.isfinite(std))
    assert np.all(np.isfinite(m.profile()(0.5)))


def _plain_copy(hmm):
    """hmmlearn's own GaussianHMM (log-space recursions) with the same parameters."""
    plain = GaussianHMM(hmm.n_components, "full", implementation="log")
    plain.n_features = hmm.n_features
    plain.startprob_ = hmm.startprob_
    plain.transmat_ = hmm.transmat_
    plain.means_ = hmm.means_
    plain.covars_ = hmm.covars_
    return plain


def test_scaled_estep_equals_hmmlearn_log_space(fitted, data):
    X, y = data
    Z = np.column_stack([X[:, -1], y])
    hmm = fitted.hmm_
    plain = _plain_copy(hmm)
    stats, logprob = hmm._do_estep(Z, [T] * 3)
    assert logprob == pytest.approx(plain.score(Z, [T] * 3), rel=1e-10)
    post = plain.predict_proba(Z, [T] * 3)
    np.testing.assert_allclose(stats["post"], post.sum(axis=0), atol=1e-8)
    np.testing.assert_allclose(stats["obs"], post.T @ Z, atol=1e-8)
    ref = GaussianHMM(hmm.n_components, "full", params="stmc")
    ref.n_features = 3
    ref.startprob_, ref.transmat_ = hmm.startprob_, hmm.transmat_
    ref.means_, ref.covars_ = hmm.means_, hmm.covars_
    ref_stats, _ = ref._do_estep(Z, [T] * 3)
    np.testing.assert_allclose(stats["trans"], ref_stats["trans"], atol=1e-8)
    np.testing.assert_allclose(stats["obs*obs.T"], ref_stats["obs*obs.T"], atol=1e-8)


def test_scaled_estep_falls_back_to_log_space_on_underflow(fitted):
    # left-to-right HMM, then a sample that only the (unreachable) first state explains:
    # after the per-frame shift the reachable state's likelihood underflows to 0
    hmm = fitted.hmm_.__class__(n_components=2, covariance_type="full")
    hmm.n_features = 2
    hmm.startprob_ = np.array([1.0, 0.0])
    hmm.transmat_ = np.array([[0.5, 0.5], [0.0, 1.0]])
    hmm.means_ = np.array([[0.0, 0.0], [1.0, 1.0]])
    hmm.covars_ = np.array([np.eye(2) * 1e-4, np.eye(2) * 1e-4])
    Z = np.array([[0.0, 0.0], [1.0, 1.0], [0.0, 0.0]])
    with pytest.raises(ValueError, match="underflow"):
        hmm._fit_shifted_scaling(Z)  # the fast path fails here ...
    _, logprob = hmm._do_estep(Z, [3])  # ... and the E-step redoes it in log space
    assert np.isfinite(logprob)
    assert logprob == pytest.approx(_plain_copy(hmm).score(Z), rel=1e-10)
    assert hmm.implementation == "log"


def test_log_likelihood_matches_hmmlearn_score(fitted, data):
    X, y = data
    Z = np.column_stack([X[:, -1], y])
    ll = fitted.log_likelihood(X, y)
    assert ll == pytest.approx(_plain_copy(fitted.hmm_).score(Z, [T] * 3), rel=1e-10)
    # the fitted profile explains its own training data better than a shifted one
    assert ll > fitted.log_likelihood(X, y + 0.2)
