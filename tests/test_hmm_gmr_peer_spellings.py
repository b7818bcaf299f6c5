"""HMM-GMR takes hmmlearn's ``lengths=`` and answers hmmlearn's ``sample()``.

Peer: ``hmmlearn.hmm.GaussianHMM`` built with the fitted parameters samples the same
sequence for the same seed, and scores the same log-likelihood over the same sequences.
"""

import warnings

import numpy as np
import pytest
from hmmlearn.hmm import GaussianHMM

from asm import HMMGMRRegressor, InterpolatedGMRRegressor
from asm.synthetic import make_insertion_like_library


@pytest.fixture(scope="module")
def table():
    X, y, _ = make_insertion_like_library(
        [0.05, 0.1, 0.15], n_samples=60, noise=0.1, random_state=0
    )
    return X, y[:, 2:3]


def _fit(X, y, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return HMMGMRRegressor(n_states=4, n_iter=15, random_state=0).fit(X, y, **kw)


def test_lengths_of_the_recordings_give_the_default_fit(table):
    X, y = table
    a, b = _fit(X, y), _fit(X, y, lengths=[60, 60, 60])
    np.testing.assert_array_equal(a.hmm_.means_, b.hmm_.means_)
    assert a.n_recordings_ == b.n_recordings_ == 3


def test_lengths_may_split_recordings_further(table):
    X, y = table
    m = _fit(X, y, lengths=[30, 30, 60, 60])
    assert m.n_recordings_ == 4
    # hmmlearn scores the same sequences the same way with the same parameters
    peer = GaussianHMM(n_components=4, covariance_type="full")
    peer.startprob_, peer.transmat_ = m.hmm_.startprob_, m.hmm_.transmat_
    peer.means_, peer.covars_ = m.hmm_.means_, m.hmm_.covars_
    Z = np.column_stack([X[:, -1], y])
    assert m.hmm_.score(Z, [30, 30, 60, 60]) == pytest.approx(peer.score(Z, [30, 30, 60, 60]))


@pytest.mark.parametrize(
    ("lengths", "match"),
    [
        ([90, 90], "runs across a recording boundary of X at row 60"),
        ([60, 60, 50], "summing to the 180 rows"),
        ([60.0, 60.0, 60.0], "positive integers"),
        ([0, 60, 120], "positive integers"),
    ],
)
def test_lengths_that_do_not_fit_the_table_are_refused(table, lengths, match):
    X, y = table
    with pytest.raises(ValueError, match=f"lengths: .*{match}"):
        _fit(X, y, lengths=lengths)


def test_sample_is_hmmlearns_sample_of_the_fitted_hmm(table):
    X, y = table
    m = _fit(X, y)
    peer = GaussianHMM(n_components=4, covariance_type="full")
    peer.startprob_, peer.transmat_ = m.hmm_.startprob_, m.hmm_.transmat_
    peer.means_, peer.covars_ = m.hmm_.means_, m.hmm_.covars_
    Z, states = m.sample(50, random_state=7)
    Zp, states_p = peer.sample(50, random_state=7)
    np.testing.assert_array_equal(states, states_p)
    np.testing.assert_allclose(Z, Zp, rtol=1e-12)
    assert Z.shape == (50, 2)  # (s, Fz)
    # the samples follow the model: s rises with the state index (time-ordered states)
    means = [Z[states == k, 0].mean() for k in np.unique(states)]
    assert np.all(np.diff(means) > 0)


def test_interpolated_gmr_fits_its_sub_models_through_the_public_fit(table):
    X, y = table
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        interp = InterpolatedGMRRegressor(n_states=4, n_iter=15, random_state=0).fit(X, y)
    for c, sub in zip(interp.conditions_[:, 0], interp.models_, strict=True):
        rows = np.isclose(X[:, 0], c)
        alone = _fit(X[rows], y[rows])
        np.testing.assert_array_equal(sub.hmm_.means_, alone.hmm_.means_)
        assert (sub.n_features_in_, sub.n_recordings_) == (2, 1)
