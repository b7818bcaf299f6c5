""":class:`asm.regularized_hmm.RegularizedGaussianHMM` against hmmlearn's ``GaussianHMM``.

The subclass overrides hmmlearn's private ``_do_estep``, ``_compute_log_likelihood``,
``_accumulate_sufficient_statistics`` and ``_do_mstep``. Two things can break it: hmmlearn
renaming or re-signing those hooks (then the overrides silently stop being called, or are
called with other arguments), and an override computing something else than the method it
replaces. Both are checked here: the hooks' signatures and that ``fit`` calls them, and each
override against hmmlearn's own method on the same model with the regularization at zero (the
only difference the subclass documents), at the tolerance of the same sums in another order.
"""

from __future__ import annotations

import inspect

import numpy as np
import pytest
from hmmlearn.base import BaseHMM
from hmmlearn.hmm import GaussianHMM

from asm.regularized_hmm import RegularizedGaussianHMM, init_time_ordered

SAME = {"rtol": 1e-9, "atol": 1e-12}  # the same sums, batched or per state

#: hook -> the parameters our override is written for (and calls its base with)
HOOKS = {
    "_do_estep": ["self", "X", "lengths"],
    "_compute_log_likelihood": ["self", "X"],
    "_accumulate_sufficient_statistics": [
        "self",
        "stats",
        "X",
        "lattice",
        "posteriors",
        "fwdlattice",
        "bwdlattice",
    ],
    "_do_mstep": ["self", "stats"],
    "_initialize_sufficient_statistics": ["self"],
    "_estep_begin": ["self"],
    "_fit_log": ["self", "X"],
    "_compute_posteriors_log": ["self", "fwdlattice", "bwdlattice"],
}


@pytest.mark.parametrize("name", sorted(HOOKS))
def test_hmmlearn_still_has_the_hooks_with_these_signatures(name):
    for cls in (GaussianHMM, BaseHMM):
        hook = getattr(cls, name, None)
        assert callable(hook), f"{cls.__name__}.{name} is gone"
        assert list(inspect.signature(hook).parameters) == HOOKS[name], (cls.__name__, name)


def _data(seed=0, n=(60, 45), d=3):
    rng = np.random.default_rng(seed)
    parts = []
    for length in n:
        s = np.linspace(0.0, 1.0, length)
        parts.append(np.column_stack([s, np.sin(3 * s), np.cos(2 * s)][:d]))
        parts[-1][:, 1:] += 0.1 * rng.normal(size=(length, d - 1))
    return np.vstack(parts), np.array(n)


def _pair(X, lengths, k=3):
    """Ours (reg 0) and hmmlearn's GaussianHMM with the same parameters and M-step choices."""
    ours = RegularizedGaussianHMM(n_components=k, reg_covar=0.0, n_iter=1)
    init_time_ordered(ours, X, lengths, 1e-3)
    peer = GaussianHMM(
        n_components=k, covariance_type="full", min_covar=0.0, covars_prior=0.0,
        covars_weight=1.0, means_prior=0.0, means_weight=0.0, params="stmc",
        init_params="", implementation="log", n_iter=1,
    )  # fmt: skip
    peer.n_features = X.shape[1]
    peer.startprob_ = ours.startprob_.copy()
    peer.transmat_ = ours.transmat_.copy()
    peer.means_ = ours.means_.copy()
    peer.covars_ = ours.covars_.copy()
    return ours, peer


def test_the_log_likelihood_of_the_frames_is_hmmlearns():
    X, lengths = _data()
    ours, peer = _pair(X, lengths)
    np.testing.assert_allclose(
        ours._compute_log_likelihood(X), peer._compute_log_likelihood(X), **SAME
    )


def test_the_e_step_is_hmmlearns():
    """Scaled, shifted forward-backward and batched statistics vs hmmlearn's log-space E-step."""
    X, lengths = _data(1)
    ours, peer = _pair(X, lengths)
    stats, logprob = ours._do_estep(X, lengths)
    want, want_logprob = peer._do_estep(X, lengths)
    assert logprob == pytest.approx(want_logprob, rel=1e-10)
    assert set(want) <= set(stats)
    for key in want:
        np.testing.assert_allclose(stats[key], want[key], err_msg=key, **SAME)
    assert ours.implementation == "log"  # restored after the scaled pass


def test_the_accumulated_statistics_are_hmmlearns_on_the_same_posteriors():
    X, lengths = _data(2)
    ours, peer = _pair(X, lengths)
    lattice, _, post, fwd, bwd = peer._fit_log(X[: lengths[0]])
    a, b = ours._initialize_sufficient_statistics(), peer._initialize_sufficient_statistics()
    ours._accumulate_sufficient_statistics(a, X[: lengths[0]], lattice, post, fwd, bwd)
    peer._accumulate_sufficient_statistics(b, X[: lengths[0]], lattice, post, fwd, bwd)
    for key in b:
        np.testing.assert_allclose(a[key], b[key], err_msg=key, **SAME)


def test_one_baum_welch_iteration_is_hmmlearns_without_regularization():
    X, lengths = _data(3)
    ours, peer = _pair(X, lengths)
    ours.fit(X, lengths)
    peer.fit(X, lengths)
    for name in ("startprob_", "transmat_", "means_", "covars_"):
        np.testing.assert_allclose(getattr(ours, name), getattr(peer, name), err_msg=name, **SAME)
    # and the regularization is what it says: reg * I added to every covariance
    reg = RegularizedGaussianHMM(n_components=3, reg_covar=0.25, n_iter=1)
    init_time_ordered(reg, X, lengths, 1e-3)
    reg.fit(X, lengths)
    np.testing.assert_allclose(reg.covars_, peer.covars_ + 0.25 * np.eye(3), **SAME)


def test_fit_calls_the_overrides():
    X, lengths = _data(4)
    calls = []

    class Spy(RegularizedGaussianHMM):
        def _do_estep(self, X, lengths):
            calls.append("estep")
            return super()._do_estep(X, lengths)

        def _accumulate_sufficient_statistics(self, stats, X, *rest):
            calls.append("accumulate")
            return super()._accumulate_sufficient_statistics(stats, X, *rest)

        def _compute_log_likelihood(self, X):
            calls.append("loglik")
            return super()._compute_log_likelihood(X)

        def _do_mstep(self, stats):
            calls.append("mstep")
            return super()._do_mstep(stats)

    spy = Spy(n_components=3, n_iter=2)
    init_time_ordered(spy, X, lengths, 1e-3)
    spy.fit(X, lengths)
    for hook in ("estep", "accumulate", "loglik", "mstep"):
        assert hook in calls, hook
    assert calls.count("accumulate") >= len(lengths)  # once per sequence per E-step
