"""The Gaussian HMM that :class:`asm.hmm_gmr.HMMGMRRegressor` fits by Baum–Welch.

A subclass of ``hmmlearn.hmm.GaussianHMM`` with the choices the estimator documents (Girgin
and Ugur, §II-C, do not state them): ``reg_covar * I`` added to every state covariance after
every M-step, honest convergence (:class:`_HonestMonitor`), a scaled E-step on emission
likelihoods shifted by their per-frame maximum, and a time-ordered, deterministic
initialisation (:func:`init_time_ordered`). :func:`fit_hmm` runs the fit with hmmlearn's log
messages captured; :func:`build_hmm` rebuilds a fitted model from its parameters (loading).
"""

from __future__ import annotations

import logging
from typing import Any

import numpy as np
from hmmlearn import _hmmc
from hmmlearn import _utils as _hmm_utils
from hmmlearn.base import BaseHMM, ConvergenceMonitor
from hmmlearn.hmm import GaussianHMM
from numpy.typing import NDArray
from scipy import linalg
from threadpoolctl import threadpool_limits

__all__ = ["RegularizedGaussianHMM", "build_hmm", "fit_hmm", "init_time_ordered", "to_type"]

# occupancy below which a state counts as unused in an M-step (in expected samples)
_DEAD_OCCUPANCY = 1e-6


class _HonestMonitor(ConvergenceMonitor):
    """Converged only when the last log-likelihood change is below ``tol`` in size."""

    def report(self, log_prob: float) -> None:
        # hmmlearn's report logs a warning on every decrease; we judge convergence ourselves
        self.history.append(log_prob)
        self.iter += 1

    @property
    def converged(self) -> bool:
        return len(self.history) >= 2 and abs(self.history[-1] - self.history[-2]) < self.tol


class RegularizedGaussianHMM(GaussianHMM):
    """``GaussianHMM`` whose M-step adds ``reg_covar * I`` to every state covariance.

    Means and covariances are re-estimated here (not by hmmlearn) so that a state with
    vanishing occupancy keeps its previous parameters instead of becoming ``0 / 0``; the start
    and transition probabilities use hmmlearn's update. The expected state occupancies of the
    last E-step are kept in ``occupancy_``.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.regularized_hmm import RegularizedGaussianHMM
    >>> rng = np.random.default_rng(0)
    >>> Z = np.concatenate([rng.normal(0.0, 1.0, (50, 1)), rng.normal(5.0, 1.0, (50, 1))])
    >>> hmm = RegularizedGaussianHMM(n_components=2, reg_covar=1e-3, random_state=0).fit(Z)
    >>> print(np.round(np.sort(hmm.means_.ravel())))
    [0. 5.]
    """

    def __init__(
        self,
        n_components: int = 1,
        covariance_type: str = "full",
        reg_covar: float = 1e-6,
        n_iter: int = 100,
        tol: float = 1e-2,
        random_state: Any = None,
    ) -> None:
        super().__init__(
            n_components=n_components,
            covariance_type=covariance_type,
            min_covar=reg_covar,
            covars_prior=0.0,
            covars_weight=1.0,
            means_prior=0.0,
            means_weight=0.0,
            n_iter=n_iter,
            tol=tol,
            random_state=random_state,
            params="stmc",
            init_params="",
            implementation="log",
        )
        self.reg_covar = reg_covar
        self.monitor_ = _HonestMonitor(tol, n_iter, False)

    def _compute_log_likelihood(self, X):
        if self.covariance_type != "full":
            return super()._compute_log_likelihood(X)
        # all states at once: batched Cholesky, inverse factors and one batched product
        # (hmmlearn loops over states with a scipy call each); raises LinAlgError if a
        # covariance is not positive definite
        chol = np.linalg.cholesky(self._covars_)  # (k, d, d)
        linv = np.linalg.inv(chol)
        log_det = 2.0 * np.log(np.diagonal(chol, axis1=1, axis2=2)).sum(axis=1)
        diff = X[None, :, :] - self.means_[:, None, :]  # (k, T, d)
        z = np.matmul(diff, np.swapaxes(linv, 1, 2))
        maha = np.einsum("ktd,ktd->kt", z, z)
        d = X.shape[1]
        return (-0.5 * (d * np.log(2 * np.pi) + maha + log_det[:, None])).T

    def _do_estep(self, X, lengths):
        # Forward-backward with per-frame scaling (hmmlearn's "scaling" recursions) on
        # emission likelihoods shifted by their per-frame maximum: the shift cancels in the
        # posteriors and is added back to the log-likelihood, so nothing underflows in the
        # usual case and the recursions are several times cheaper than the log-space ones.
        # A sequence whose scaled pass still underflows is redone in log space.
        stats = self._initialize_sufficient_statistics()
        self._estep_begin()
        curr_logprob = 0.0
        try:
            for sub_X in _hmm_utils.split_X_lengths(X, lengths):
                try:
                    self.implementation = "scaling"
                    out = self._fit_shifted_scaling(sub_X)
                except ValueError:
                    self.implementation = "log"
                    out = self._fit_log(sub_X)
                lattice, logprob, posteriors, fwdlattice, bwdlattice = out
                self._accumulate_sufficient_statistics(
                    stats, sub_X, lattice, posteriors, fwdlattice, bwdlattice
                )
                curr_logprob += logprob
        finally:
            self.implementation = "log"
        return stats, curr_logprob

    def _fit_shifted_scaling(self, X):
        log_frame = self._compute_log_likelihood(X)
        shift = log_frame.max(axis=1, keepdims=True)
        frameprob = np.exp(log_frame - shift)
        log_prob, fwd, scaling = _hmmc.forward_scaling(self.startprob_, self.transmat_, frameprob)
        if not np.isfinite(log_prob):
            raise ValueError("scaled forward pass failed")
        bwd = _hmmc.backward_scaling(self.startprob_, self.transmat_, frameprob, scaling)
        with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
            # an overflow here is detected below and the sequence is redone in log space
            posteriors = fwd * bwd
            posteriors /= posteriors.sum(axis=1, keepdims=True)
        if not np.all(np.isfinite(posteriors)):
            raise ValueError("scaled backward pass failed")
        return frameprob, log_prob + float(shift.sum()), posteriors, fwd, bwd

    def _compute_posteriors_log(self, fwdlattice, bwdlattice):
        # same as hmmlearn's (normalised exp of fwd + bwd), without scipy's logsumexp overhead
        g = fwdlattice + bwdlattice
        g -= g.max(axis=1, keepdims=True)
        np.exp(g, out=g)
        g /= g.sum(axis=1, keepdims=True)
        return g

    def _accumulate_sufficient_statistics(
        self, stats, X, lattice, posteriors, fwdlattice, bwdlattice
    ):
        if self.covariance_type not in ("full", "tied"):
            return super()._accumulate_sufficient_statistics(
                stats, X, lattice, posteriors, fwdlattice, bwdlattice
            )
        # same statistics as hmmlearn, with the (n_states, d, d) outer-product sum done by
        # one batched matrix product instead of an unoptimised three-operand einsum
        BaseHMM._accumulate_sufficient_statistics(
            self, stats, X, lattice, posteriors, fwdlattice, bwdlattice
        )
        stats["post"] += posteriors.sum(axis=0)
        stats["obs"] += posteriors.T @ X
        weighted = posteriors.T[:, :, None] * X[None, :, :]  # (k, T, d)
        stats["obs*obs.T"] += np.matmul(np.swapaxes(weighted, 1, 2), X)

    def _do_mstep(self, stats):
        BaseHMM._do_mstep(self, stats)  # start and transition probabilities
        post = stats["post"]
        alive = post > _DEAD_OCCUPANCY
        d = self.n_features
        eye = np.eye(d)
        reg = self.reg_covar
        means = np.array(self.means_, copy=True)
        means[alive] = stats["obs"][alive] / post[alive, None]
        ct = self.covariance_type
        cov = np.array(self._covars_, copy=True)
        if ct == "full":
            second = stats["obs*obs.T"][alive] / post[alive, None, None]
            c = second - means[alive, :, None] * means[alive, None, :]
            cov[alive] = 0.5 * (c + np.swapaxes(c, 1, 2)) + reg * eye
        elif ct == "tied":
            if alive.any():
                c = stats["obs*obs.T"].sum(axis=0) - np.einsum("k,ki,kj->ij", post, means, means)
                c /= post.sum()
                cov = 0.5 * (c + c.T) + reg * eye
        else:
            var = stats["obs**2"][alive] / post[alive, None] - means[alive] ** 2
            cov[alive] = np.maximum(var, 0.0) + reg
        self.means_ = means
        self._covars_ = cov
        # a state never left nor entered has a zero transition row; keep it a distribution
        rows = self.transmat_.sum(axis=1)
        if np.any(rows == 0):
            dead = np.flatnonzero(rows == 0)
            self.transmat_[dead, dead] = 1.0
        self.occupancy_ = post.copy()


class _CaptureLog(logging.Filter):
    """Swallow hmmlearn log records during a fit (we report problems ourselves)."""

    def __init__(self) -> None:
        super().__init__()
        self.records: list[logging.LogRecord] = []

    def filter(self, record: logging.LogRecord) -> bool:
        self.records.append(record)
        return False


def fit_hmm(
    Zs: NDArray[np.float64],
    lengths: NDArray[np.int_],
    *,
    n_states: int,
    covariance_type: str,
    reg_covar: float,
    n_iter: int,
    tol: float,
    random_state: Any = None,
) -> RegularizedGaussianHMM:
    """Fit the regularized HMM by Baum–Welch from the time-ordered initialisation.

    Parameters
    ----------
    Zs : ndarray of shape (n_samples, 1 + n_channels)
        Standardised ``(s, channels)`` rows, recordings contiguous.
    lengths : ndarray of int, shape (n_recordings,)
        Rows per recording.
    n_states, covariance_type, reg_covar, n_iter, tol, random_state
        As for :class:`asm.hmm_gmr.HMMGMRRegressor` (already checked).

    Returns
    -------
    RegularizedGaussianHMM
        The fitted model, in standardised units, with finite parameters.

    Raises
    ------
    ValueError
        If Baum–Welch fails or produces non-finite parameters.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.regularized_hmm import fit_hmm
    >>> s = np.linspace(0.0, 1.0, 40)
    >>> Z = np.column_stack([s, np.where(s < 0.5, 0.0, 1.0)])  # one recording, a step at s = 0.5
    >>> hmm = fit_hmm(Z, np.array([40]), n_states=2, covariance_type="full", reg_covar=1e-3,
    ...               n_iter=20, tol=1e-2, random_state=0)
    >>> print(np.round(hmm.means_[:, 1], 2))
    [0. 1.]
    """
    hmm = RegularizedGaussianHMM(
        n_components=n_states,
        covariance_type=covariance_type,
        reg_covar=reg_covar,
        n_iter=n_iter,
        tol=tol,
        random_state=random_state,
    )
    init_time_ordered(hmm, Zs, lengths, reg_covar)
    log = logging.getLogger("hmmlearn.base")
    capture = _CaptureLog()
    log.addFilter(capture)
    try:
        # the E-step products are small; threaded BLAS only adds contention there
        with np.errstate(divide="ignore", under="ignore"), threadpool_limits(1, "blas"):
            hmm.fit(Zs, lengths)
    except (ValueError, linalg.LinAlgError) as exc:
        raise ValueError(
            f"fit: Baum–Welch failed ({exc}); increase reg_covar or reduce n_states"
        ) from exc
    finally:
        log.removeFilter(capture)

    history = np.asarray(hmm.monitor_.history, dtype=np.float64)
    params_ok = all(np.all(np.isfinite(a)) for a in (hmm.means_, hmm.covars_, hmm.transmat_))
    if not params_ok or not np.all(np.isfinite(history)):
        raise ValueError(
            "fit: Baum–Welch produced non-finite parameters; increase reg_covar or reduce n_states"
        )
    return hmm


def init_time_ordered(
    hmm: RegularizedGaussianHMM, Zs: NDArray[np.float64], lengths: NDArray[np.int_], reg: float
) -> None:
    """Set start, transition, means and covariances of ``hmm`` in time order (see module).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.regularized_hmm import RegularizedGaussianHMM, init_time_ordered
    >>> s = np.linspace(0.0, 1.0, 40)
    >>> Z = np.column_stack([s, 2.0 * s])
    >>> hmm = RegularizedGaussianHMM(n_components=4)
    >>> init_time_ordered(hmm, Z, np.array([40]), 1e-3)
    >>> print(np.round(hmm.means_[:, 0], 2), np.round(hmm.startprob_, 2))
    [0.12 0.37 0.63 0.88] [1. 0. 0. 0.]
    """
    k = hmm.n_components
    n, d = Zs.shape
    order = np.argsort(Zs[:, 0], kind="stable")
    segments = np.array_split(order, k)
    label = np.empty(n, dtype=int)
    for i, seg in enumerate(segments):
        label[seg] = i
    global_cov = np.cov(Zs, rowvar=False).reshape(d, d)
    means = np.empty((k, d))
    covs = np.empty((k, d, d))
    for i, seg in enumerate(segments):
        z = Zs[seg]
        means[i] = z.mean(axis=0)
        c = np.cov(z, rowvar=False).reshape(d, d) if len(seg) > 1 else global_cov
        covs[i] = 0.5 * (c + c.T) + reg * np.eye(d)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    eps = 1e-3
    startprob = np.bincount(label[starts], minlength=k).astype(np.float64) + eps
    startprob /= startprob.sum()
    n_rec = max(len(lengths), 1)
    transmat = np.zeros((k, k))
    for i in range(k):
        dur = max(len(segments[i]) / n_rec, 1.0)
        stay = 1.0 - 1.0 / dur if i < k - 1 else 1.0
        transmat[i, i] = max(stay, 0.5) if i < k - 1 else 1.0
        if i < k - 1:
            transmat[i, i + 1 :] = eps / (k - i - 1)
            transmat[i, i + 1] += 1.0 - transmat[i, i] - eps
    transmat /= transmat.sum(axis=1, keepdims=True)
    hmm.n_features = d
    hmm.startprob_ = startprob
    hmm.transmat_ = transmat
    hmm.means_ = means
    hmm.covars_ = to_type(covs, hmm.covariance_type)


def to_type(covs: NDArray[np.float64], covariance_type: str) -> NDArray[np.float64]:
    """Full (k, d, d) covariances -> hmmlearn's storage for ``covariance_type``.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.regularized_hmm import to_type
    >>> covs = np.array([np.diag([1.0, 2.0])])
    >>> print(to_type(covs, "diag"), to_type(covs, "full").shape)
    [[1. 2.]] (1, 2, 2)
    """
    if covariance_type == "full":
        return covs
    if covariance_type == "tied":
        return covs.mean(axis=0)
    return np.einsum("kii->ki", covs)


def build_hmm(
    startprob: NDArray[np.float64],
    transmat: NDArray[np.float64],
    means: NDArray[np.float64],
    covs: NDArray[np.float64],
    covariance_type: str,
    fitted: RegularizedGaussianHMM | None = None,
) -> RegularizedGaussianHMM:
    """Build a fitted HMM from its parameters (full ``covs`` of shape (k, d, d)).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.regularized_hmm import build_hmm
    >>> hmm = build_hmm(np.array([1.0, 0.0]), np.array([[0.9, 0.1], [0.0, 1.0]]),
    ...                 np.array([[0.0], [1.0]]), np.array([np.eye(1), np.eye(1)]), "full")
    >>> print(hmm.n_components, hmm.covars_.shape)
    2 (2, 1, 1)
    """
    k, d = means.shape
    if fitted is not None:
        hmm = fitted
    else:
        hmm = RegularizedGaussianHMM(n_components=k, covariance_type=covariance_type)
    if not (np.all(startprob >= 0) and np.isclose(startprob.sum(), 1.0)):
        raise ValueError("startprob must be a distribution")
    if not (np.all(transmat >= 0) and np.allclose(transmat.sum(axis=1), 1.0)):
        raise ValueError("transmat rows must be distributions")
    for i in range(k):
        try:
            linalg.cholesky(covs[i], lower=True)
        except linalg.LinAlgError as exc:
            raise ValueError(f"covariance of state {i} is not positive definite") from exc
    hmm.n_features = d
    hmm.startprob_ = np.array(startprob, dtype=np.float64)
    hmm.transmat_ = np.array(transmat, dtype=np.float64)
    hmm.means_ = np.array(means, dtype=np.float64)
    hmm.covars_ = to_type(np.array(covs, dtype=np.float64), covariance_type)
    return hmm
