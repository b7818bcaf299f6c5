"""A splitter that ignores groups is noticed (RecordingSplitWarning); a scaler that leaves s alone.

Known answers: on the synthetic library with 0.2 N of noise, a shuffled 5-fold RMSE is
optimistic against leave-one-depth-out (the issue measured 0.22 N against 0.30 N); the
warning fires for both KFold variants and never for a group splitter. A ColumnTransformer
that standardises the task parameters and passes ``s`` through gives the same prediction as
the model on the raw table (the tricube kernel with its automatic bandwidth is invariant to
an affine change of units).
"""

import warnings

import numpy as np
import pytest
from sklearn.compose import ColumnTransformer
from sklearn.model_selection import GroupKFold, KFold, LeaveOneGroupOut, cross_val_score
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from asm import HMMGMRRegressor, LWRRBFRegressor, NearestDemoRegressor
from asm.model_selection import (
    LeaveOneConditionOut,
    RecordingSplitWarning,
    condition_groups,
    cut_recordings,
)
from asm.synthetic import make_insertion_like_library


@pytest.fixture(scope="module")
def library():
    return make_insertion_like_library(noise=0.2, random_state=0)


def _rmse(model, X, y, cv, groups=None):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = -cross_val_score(
            model, X, y, groups=groups, cv=cv, scoring="neg_root_mean_squared_error"
        )
    return r.mean(), {type(w.message) for w in caught}


def test_a_shuffled_kfold_warns_and_is_optimistic(library):
    X, y, depth = library
    shuffled, kinds = _rmse(LWRRBFRegressor(), X, y, KFold(5, shuffle=True, random_state=0))
    assert RecordingSplitWarning in kinds
    held_out, kinds = _rmse(LWRRBFRegressor(), X, y, LeaveOneGroupOut(), groups=depth)
    assert RecordingSplitWarning not in kinds
    # the figures of the issue: 0.22 N shuffled, 0.30 N leave-one-depth-out
    assert shuffled == pytest.approx(0.225, abs=0.01)
    assert held_out == pytest.approx(0.298, abs=0.01)


@pytest.mark.parametrize("model", [NearestDemoRegressor(), HMMGMRRegressor(n_states=4)])
def test_cv_5_without_groups_warns_for_every_model(library, model):
    X, y, _ = library
    with pytest.warns(RecordingSplitWarning, match="look cut"):
        cross_val_score(model, X, y[:, :2], cv=5)


def test_group_splitters_are_silent(library):
    X, y, _ = library
    with warnings.catch_warnings():
        warnings.simplefilter("error", RecordingSplitWarning)
        cross_val_score(NearestDemoRegressor(), X, y, cv=LeaveOneConditionOut())
        cross_val_score(NearestDemoRegressor(), X, y, groups=condition_groups(X), cv=GroupKFold(3))


def test_cut_recordings_known_answers():
    s = np.linspace(0, 1, 50)
    X = np.column_stack([np.repeat([0.1, 0.2, 0.3, 0.4], 50), np.tile(s, 4)])
    assert cut_recordings(X) == []
    assert cut_recordings(np.delete(X, np.arange(110, 140, 4), axis=0)) == [2]  # thinned out
    assert cut_recordings(X[:-20]) == [3]  # its end went elsewhere
    # a recording sampled irregularly (not on a grid) is not judged, whatever its gaps
    rng = np.random.default_rng(0)
    Xr = X.copy()
    Xr[50:100, 1] = np.sort(rng.uniform(0, 1, 50))
    assert cut_recordings(Xr) == []


def test_a_scaler_on_every_column_is_refused_with_the_workaround(library):
    X, y, _ = library
    with pytest.raises(ValueError, match=r"ColumnTransformer.*passthrough"):
        make_pipeline(StandardScaler(), LWRRBFRegressor()).fit(X, y)


def test_a_scaler_that_leaves_s_alone_gives_the_raw_table_prediction(library):
    X, y, _ = library
    scale_params = ColumnTransformer(
        [("scale", StandardScaler(), slice(0, -1))], remainder="passthrough"
    )
    piped = make_pipeline(scale_params, LWRRBFRegressor()).fit(X, y)
    plain = LWRRBFRegressor().fit(X, y)
    q = np.column_stack([np.full(9, 0.13), np.linspace(0, 1, 9)])
    np.testing.assert_allclose(piped.predict(q), plain.predict(q), rtol=1e-9, atol=1e-9)
