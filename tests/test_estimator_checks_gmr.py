"""scikit-learn's estimator checks for the GMR-based sensory models.

Most of sklearn's checks feed random matrices (``make_regression``, normal or uniform noise) as
``X``. Under the table contract (:mod:`asm.table`) the last column of ``X`` is the progress
``s`` in ``[0, 1]`` and the rows of one recording are contiguous with ``s`` non-decreasing, so
such matrices are invalid input and our estimators reject them with a ``ValueError`` — which
is the required behaviour. Those checks are listed below with their reason and run in strict
xfail mode (a listed check that starts passing fails the suite, so the list stays honest).
Contract-valid counterparts of the most important ones follow at the end of the file.
"""

import pickle

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.utils.estimator_checks import parametrize_with_checks

from asm.hmm_gmr import HMMGMRRegressor
from asm.interpolated_gmr import InterpolatedGMRRegressor
from asm.table import stack_table

_S_RANGE = "random X: its last column (progress s) leaves [0, 1], rejected by the table contract"
_RECORDINGS = (
    "random X: progress s goes back (or task parameters change) at almost every row, giving "
    "one-row recordings, rejected by the table contract"
)
_COMMON = {
    "check_estimators_overwrite_params": _S_RANGE,
    "check_dont_overwrite_parameters": _S_RANGE,
    "check_estimators_fit_returns_self": _S_RANGE,
    "check_readonly_memmap_input": _S_RANGE,
    "check_n_features_in_after_fitting": _S_RANGE,
    "check_positive_only_tag_during_fit": _S_RANGE + " (X - X.min() is positive, not <= 1)",
    "check_estimators_dtypes": _S_RANGE,
    "check_pipeline_consistency": _S_RANGE,
    "check_estimators_pickle": _S_RANGE,
    "check_f_contiguous_array_estimator": _S_RANGE,
    "check_regressors_train": _S_RANGE,
    "check_regressor_data_not_an_array": _S_RANGE,
    "check_regressor_multioutput": _S_RANGE,
    "check_regressors_no_decision_function": _S_RANGE,
    "check_regressors_int": _S_RANGE,
    "check_methods_sample_order_invariance": _S_RANGE,
    "check_methods_subset_invariance": _S_RANGE,
    "check_dict_unchanged": _S_RANGE,
    "check_fit_idempotent": _S_RANGE,
    "check_fit_check_is_fitted": _S_RANGE,
    "check_n_features_in": _S_RANGE,
    "check_fit2d_predict1d": _S_RANGE,
    "check_fit_score_takes_y": _RECORDINGS,
    "check_dtype_object": _RECORDINGS + " (in the fit on valid numbers before the object test)",
    "check_estimators_nan_inf": _RECORDINGS + " (in the fit on finite data before predict)",
    "check_supervised_y_2d": _RECORDINGS,
}


def _expected_failed_checks(estimator):
    failed = dict(_COMMON)
    if isinstance(estimator, HMMGMRRegressor):
        # one column is valid for HMM-GMR (just s), but the random values leave [0, 1]
        failed["check_fit2d_1feature"] = _S_RANGE
    return failed


ESTIMATORS = [
    HMMGMRRegressor(n_states=2, n_iter=5),
    InterpolatedGMRRegressor(n_states=2, n_iter=5),
]


@parametrize_with_checks(
    ESTIMATORS, expected_failed_checks=_expected_failed_checks, xfail_strict=True
)
@pytest.mark.filterwarnings("ignore::sklearn.exceptions.ConvergenceWarning")
@pytest.mark.filterwarnings("ignore::UserWarning")
def test_sklearn_estimator_checks(estimator, check):
    check(estimator)


# ---------------------------------------------------------------------------------------
# contract-valid counterparts of the checks that cannot apply
def _table(n_params):
    rng = np.random.default_rng(0)
    s = np.linspace(0, 1, 40)
    P, Ss, Y = [], [], []
    for c in (0.0, 0.5, 1.0):
        for _ in range(2):
            P.append([c] * n_params)
            Ss.append(s)
            Y.append(np.column_stack([(1 + c) * np.sin(np.pi * s), s - c]))
            Y[-1] = Y[-1] + 0.02 * rng.normal(size=Y[-1].shape)
    return stack_table(P, Ss, Y)


@pytest.mark.parametrize(
    ("est", "n_params"),
    [
        (HMMGMRRegressor(n_states=4), 0),
        (HMMGMRRegressor(n_states=4), 1),
        (InterpolatedGMRRegressor(n_states=4), 1),
    ],
)
def test_contract_valid_api_behaviour(est, n_params):
    X, y = _table(n_params)
    params_before = est.get_params()
    m = clone(est)
    assert m.fit(X, y) is m  # fit returns self
    assert est.get_params() == params_before  # parameters not overwritten
    assert m.n_features_in_ == X.shape[1]
    pred = m.predict(X)
    assert pred.shape == y.shape
    # fit is idempotent and deterministic
    np.testing.assert_array_equal(clone(est).fit(X, y).fit(X, y).predict(X), pred)
    # predict: subset and row-order invariance, dict unchanged
    state = {k: v for k, v in vars(m).items() if isinstance(v, np.ndarray)}
    perm = np.random.default_rng(1).permutation(len(X))
    np.testing.assert_allclose(m.predict(X[perm]), pred[perm], atol=1e-12)
    np.testing.assert_allclose(m.predict(X[5:17]), pred[5:17], atol=1e-12)
    for k, v in state.items():
        np.testing.assert_array_equal(getattr(m, k), v)
    # read-only and Fortran-ordered inputs, float32 and int-valued y
    Xr, yr = np.asfortranarray(X), y.copy()
    Xr.setflags(write=False)
    yr.setflags(write=False)
    np.testing.assert_allclose(clone(est).fit(Xr, yr).predict(Xr), pred, atol=1e-12)
    assert np.all(np.isfinite(clone(est).fit(X.astype(np.float32), y).predict(X)))
    assert np.all(np.isfinite(clone(est).fit(X, np.round(10 * y).astype(int)).predict(X)))
    # pickle round trip
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(m)).predict(X), pred)
    # a good fit on smooth data; HMM-GMR ignores the condition, so it can only give the
    # profile pooled over conditions (R^2 about 0.5 here), the interpolated model more
    assert m.score(X, y) > (0.9 if isinstance(m, InterpolatedGMRRegressor) else 0.4)
