"""scikit-learn's estimator checks for LWRRBFRegressor and the baselines.

Many of sklearn's checks fit on random matrices. Such a matrix is not an estimator table
(:mod:`asm.table`): its last column, the progress ``s``, leaves ``[0, 1]``, and every row has
different task parameters, so every row is a one-sample recording, which the contract rejects.
Those checks cannot apply; they are listed below with that reason, and the property each one
guards is tested here on valid tables instead (``test_*_on_tables``).
"""

from __future__ import annotations

import pickle

import joblib
import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer
from sklearn.utils.estimator_checks import parametrize_with_checks

from asm import load, save
from asm.baselines import NearestDemoRegressor, StoredProfileRegressor
from asm.lwr_rbf import LWRRBFRegressor
from asm.synthetic import make_insertion_like_library

_NOT_A_TABLE = (
    "sklearn's generated X is not an estimator table: the last column (progress s) leaves "
    "[0, 1] and the task parameters change on every row, so each row would be a one-sample "
    "recording, which asm.table rejects; the property is tested on valid tables in this file"
)
_ONE_FEATURE = (
    "a single column is a valid table for us (no task parameters, only progress s); the "
    "check's random column leaves [0, 1], so the error names s, not the feature count"
)
_TABLE_CHECKS = [
    "check_dict_unchanged",
    "check_dont_overwrite_parameters",
    "check_dtype_object",
    "check_estimators_dtypes",
    "check_estimators_fit_returns_self",
    "check_estimators_nan_inf",
    "check_estimators_overwrite_params",
    "check_estimators_pickle",
    "check_f_contiguous_array_estimator",
    "check_fit2d_predict1d",
    "check_fit_check_is_fitted",
    "check_fit_idempotent",
    "check_fit_score_takes_y",
    "check_methods_sample_order_invariance",
    "check_methods_subset_invariance",
    "check_n_features_in",
    "check_n_features_in_after_fitting",
    "check_pipeline_consistency",
    "check_positive_only_tag_during_fit",
    "check_readonly_memmap_input",
    "check_regressor_data_not_an_array",
    "check_regressor_multioutput",
    "check_regressors_int",
    "check_regressors_no_decision_function",
    "check_regressors_train",
    "check_supervised_y_2d",
]


def _expected_failed(estimator):
    out = dict.fromkeys(_TABLE_CHECKS, _NOT_A_TABLE)
    out["check_fit2d_1feature"] = _ONE_FEATURE
    return out


ESTIMATORS = [LWRRBFRegressor(n_basis=5), NearestDemoRegressor(), StoredProfileRegressor()]


@parametrize_with_checks(ESTIMATORS, expected_failed_checks=_expected_failed)
def test_sklearn_compatible(estimator, check):
    check(estimator)


# ----------------------------------------------------------------------------- on tables
FACTORIES = {
    "lwr": lambda: LWRRBFRegressor(n_basis=15),
    "lwr_profile": lambda: LWRRBFRegressor(n_basis=15, solver="profile"),
    "nearest": NearestDemoRegressor,
    "stored": StoredProfileRegressor,
}


@pytest.fixture(scope="module")
def table():
    X, y, g = make_insertion_like_library(
        [0.04, 0.08, 0.12, 0.16], n_samples=60, length_jitter=5, random_state=0
    )
    return X, y, g


def _query(X):
    rng = np.random.default_rng(1)
    depth = rng.uniform(0.05, 0.15, 40)
    s = rng.uniform(0, 1, 40)
    return np.column_stack([depth, s])


@pytest.mark.parametrize("name", FACTORIES)
def test_fit_returns_self_and_is_idempotent_on_tables(name, table):
    X, y, _ = table
    est = FACTORIES[name]()
    assert est.fit(X, y) is est
    q = _query(X)
    p1 = est.predict(q)
    p2 = est.fit(X, y).predict(q)
    np.testing.assert_array_equal(p1, p2)
    assert est.n_features_in_ == 2
    assert np.all(np.isfinite(p1)) and p1.shape == (40, 6)


@pytest.mark.parametrize("name", FACTORIES)
def test_params_untouched_and_clone_on_tables(name, table):
    X, y, _ = table
    est = FACTORIES[name]()
    before = est.get_params()
    est.fit(X, y)
    assert est.get_params() == before
    fresh = clone(est)
    with pytest.raises(NotFittedError):
        fresh.predict(_query(X))
    with pytest.raises(NotFittedError):
        fresh.profile([0.1])


@pytest.mark.parametrize("name", FACTORIES)
def test_predict_does_not_change_state_and_is_rowwise(name, table):
    X, y, _ = table
    est = FACTORIES[name]().fit(X, y)
    q = _query(X)
    state = {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in est.__dict__.items()}
    full = est.predict(q)
    for k, v in state.items():
        if isinstance(v, np.ndarray):
            np.testing.assert_array_equal(est.__dict__[k], v)
    # subset and sample-order invariance
    idx = np.random.default_rng(2).permutation(len(q))
    np.testing.assert_allclose(est.predict(q[idx]), full[idx], rtol=0, atol=1e-12)
    np.testing.assert_allclose(est.predict(q[:7]), full[:7], rtol=0, atol=1e-12)
    # profile agrees with predict
    p = est.profile(q[3, :1])
    np.testing.assert_allclose(p(float(q[3, 1])), full[3], rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", FACTORIES)
def test_dtypes_lists_readonly_and_1d_y_on_tables(name, table):
    X, y, _ = table
    ref = FACTORIES[name]().fit(X, y)
    q = _query(X)
    ro = X.copy()
    ro.setflags(write=False)
    yro = y.copy()
    yro.setflags(write=False)
    np.testing.assert_allclose(FACTORIES[name]().fit(ro, yro).predict(q), ref.predict(q))
    lists = FACTORIES[name]().fit(X.tolist(), y.tolist())
    np.testing.assert_allclose(lists.predict(q.tolist()), ref.predict(q))
    f32 = FACTORIES[name]().fit(X.astype(np.float32), y.astype(np.float32))
    np.testing.assert_allclose(f32.predict(q), ref.predict(q), atol=1e-3 * np.abs(y).max())
    fortran = FACTORIES[name]().fit(np.asfortranarray(X), np.asfortranarray(y))
    np.testing.assert_allclose(fortran.predict(q), ref.predict(q))
    one = FACTORIES[name]().fit(X, y[:, 2])
    p1 = one.predict(q)
    assert p1.shape == (40,)
    np.testing.assert_allclose(p1, ref.predict(q)[:, 2], atol=1e-9)
    assert one.profile([0.1])(0.5).shape == (1,)


@pytest.mark.parametrize("name", FACTORIES)
def test_pickle_joblib_and_asm_save_on_tables(name, table, tmp_path):
    X, y, _ = table
    est = FACTORIES[name]().fit(X, y)
    q = _query(X)
    ref = est.predict(q)
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(est)).predict(q), ref)
    joblib.dump(est, tmp_path / "m.joblib")
    np.testing.assert_array_equal(joblib.load(tmp_path / "m.joblib").predict(q), ref)
    save(est, tmp_path / "m.npz")
    loaded = load(tmp_path / "m.npz")
    assert type(loaded) is type(est) and loaded.get_params() == est.get_params()
    np.testing.assert_allclose(loaded.predict(q), ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        loaded.profile([0.1])(np.linspace(0, 1, 9)), est.profile([0.1])(np.linspace(0, 1, 9))
    )


@pytest.mark.parametrize("name", FACTORIES)
def test_pipeline_and_score_on_tables(name, table):
    X, y, _ = table
    pipe = make_pipeline(FunctionTransformer(), FACTORIES[name]()).fit(X, y)
    q = _query(X)
    np.testing.assert_allclose(pipe.predict(q), FACTORIES[name]().fit(X, y).predict(q))
    assert np.isfinite(pipe.score(X, y))


@pytest.mark.parametrize("name", FACTORIES)
def test_nan_inf_and_wrong_columns_in_predict(name, table):
    X, y, _ = table
    est = FACTORIES[name]().fit(X, y)
    for bad in (np.nan, np.inf):
        q = _query(X)
        q[0, 0] = bad
        with pytest.raises(ValueError, match=r"NaN|inf|infinity"):
            est.predict(q)
    with pytest.raises(ValueError, match="features"):
        est.predict(np.column_stack([_query(X), np.zeros(40)]))


def test_loaded_state_is_validated(table, tmp_path):
    X, y, _ = table
    save(LWRRBFRegressor(n_basis=15).fit(X, y), tmp_path / "m.npz")
    with np.load(tmp_path / "m.npz") as z:
        arrays = dict(z)
    arrays["weights_"] = arrays["weights_"][:, :3]
    np.savez(tmp_path / "bad.npz", **arrays)
    with pytest.raises(ValueError, match="weights_"):
        load(tmp_path / "bad.npz")
