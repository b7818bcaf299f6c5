r"""LWR-RBF sensory model: force/torque profiles generalized over task parameters.

Kramberger et al. 2016, §III-B, eqs. 4–13. Each recording's wrench profile is
encoded as a normalised radial-basis-function expansion over the DMP phase
``x = exp(-alpha_x s)`` (``s = t / tau`` the progress), multiplied by the phase (eqs. 4–5),

.. math:: F(x) = \frac{\sum_k v_k \Psi_k(x)}{\sum_k \Psi_k(x)} x, \qquad
          \Psi_k(x) = \exp(-h_k (x - c_k)^2),

with weights from the Moore–Penrose pseudo-inverse of the recording's system matrix
(eqs. 8–11, ``v_i = X_i^+ f_i``). The weights for a new query ``h`` come from the tricube-
weighted least squares of eq. 12 with the kernel of eq. 13 (:mod:`asm.kernels`).

Two solvers are offered for eq. 12:

``solver="weights"`` (default, fast)
    Writing ``X_i v - f_i = X_i (v - v_i) + r_i`` (``r_i`` the encoding residual, orthogonal
    to the columns of ``X_i``), the objective of eq. 12 is
    ``sum_i K_i (v - v_i)^T X_i^T X_i (v - v_i) + const``. When the recordings sample the
    progress axis alike (``X_i^T X_i`` equal up to a common factor, e.g. after resampling
    onto a common progress grid), its minimiser is the kernel-weighted combination of the
    per-recording weights ``v_i``. This solver uses that form, each recording counting
    equally whatever its number of samples, and extends it, as the paper's "locally weighted
    regression" (Atkeson et al. 1997; Ude et al. 2010) does, to a model *linear* in the task
    parameters (``degree=1``): a query costs a few microseconds (:func:`asm.kernels.lwr_weights`).
``solver="profile"``
    Eq. 12 literally: the kernel-weighted sum of squared profile errors over all samples of
    all recordings (``degree=0``), or its locally linear extension (``degree=1``:
    ``v(h') = a + B (h' - h)``), solved from precomputed Gram matrices ``X_i^T X_i`` and
    ``X_i^T f_i``. Slower (a ``(n_basis (1 + n_params))``-sized solve per query); equals
    ``"weights"`` when the recordings share one progress grid.

This module holds the regressor (eqs. 12-13). The encoding of one profile (the basis, the
system matrix, the weights and the fast evaluator of eqs. 4-11 and 20) is in
:mod:`asm._rbf_encoding`, the coverage of a recording and its bounded fit in
:mod:`asm._rbf_coverage`; their public names are re-exported here.
"""

from __future__ import annotations

import math
import numbers
import warnings
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.utils.validation import check_is_fitted

from asm._checks import WEIGHT_MAX, check_radius
from asm._lwr_spread import MeanStd, noise_variance_weights, spread_terms
from asm._profile_base import (
    ProfileFn,
    ProfileRegressorBase,
    check_profile_output,
    require_shape,
    restore_on_error,
)
from asm._rbf_coverage import (
    RBFEncodingWarning,
    coverage,
    encode_with_gaps,
    smoothness_penalty,
    unit_gram,
    warn_uncovered,
)
from asm._rbf_encoding import encode_profile, phase_rbf_basis, phase_rbf_design, rbf_profile
from asm.kernels import OUT_OF_RANGE_MODES, lwr_weights, lwr_weights_1d, resolve_bandwidth
from asm.persistence import require_array

__all__ = [
    "GAP_RIDGE_MAX",
    "N_BASIS_MAX",
    "LWRRBFRegressor",
    "RBFEncodingWarning",
    "encode_profile",
    "phase_rbf_basis",
    "phase_rbf_design",
    "rbf_profile",
]


_LN100 = math.log(100.0)
#: Largest phase decay accepted: exp(-700) ~ 1e-304 is the smallest phase value at s = 1
#: that is still a normal float64.
_MAX_ALPHA_X = 700.0
#: Smallest phase decay accepted: below it the basis centres exp(-alpha_x k / (N - 1)) are
#: too close for their widths to stay finite.
_MIN_ALPHA_X = 1e-3
#: Largest smoothness weight accepted (dimensionless, per sample).
GAP_RIDGE_MAX = 1e6
#: Largest number of basis functions accepted (as for :class:`asm.DMP`).
N_BASIS_MAX = 10_000


class LWRRBFRegressor(ProfileRegressorBase):
    """Wrench profiles over progress, generalized over task parameters.

    Kramberger et al. 2016, §III-B, eqs. 4–13.

    Parameters
    ----------
    n_basis : int, default=50
        Number of phase RBFs ``N`` per channel (eqs. 4–5), in ``[1, N_BASIS_MAX]``
        (10 000).
    bandwidth : "auto", float or array-like of shape (n_params,), default="auto"
        Radius of the tricube kernel (eq. 13) in the units of each task parameter (e.g.
        metres for a hole depth); the distance of several parameters is the Euclidean norm
        of the offsets each divided by its bandwidth. ``"auto"``: 1.5 times the widest gap
        between neighbouring distinct values of each parameter in the training data, so
        every query inside the data's range has its two bracketing neighbours in the kernel.
    degree : {0, 1}, default=1
        Local model in the task parameters: 1 = locally linear (reproduces a wrench that
        is linear in the parameters exactly), 0 = locally constant (kernel-weighted mean).
    alpha_x : float, default=ln(100)
        Decay of the DMP phase ``x = exp(-alpha_x s)`` over which the RBFs are placed; the
        default is :class:`asm.DMP`'s, so wrench model and movement share the phase as in
        the paper. In ``[1e-3, 700]``.
    overlap : float, default=0.5
        Value of each RBF at its neighbour's centre (:func:`phase_rbf_basis`).
    solver : {"weights", "profile"}, default="weights"
        How eq. 12 is solved; see the module docstring.
    out_of_range : {"raise", "nearest"}, default="raise"
        A query farther than one bandwidth from every recording has all kernel weights
        zero: ``"raise"`` gives a ``ValueError``; ``"nearest"`` uses the nearest recording's
        weights (recordings at the same distance averaged). Never NaN.
    rcond : float, default=1e-8
        Relative singular-value cut-off of the pseudo-inverse (eq. 11).
    gap_ridge : float, default=1e-3
        Weight (per sample, dimensionless) of the smoothness term that bounds the encoding
        of a recording leaving part of the progress range uncovered (a cross-validation
        fold that cut it, a recording stopping early): across the gap the profile is
        continued at its covered edge's value (:mod:`asm._rbf_coverage`). Recordings that
        cover the range are encoded by the plain pseudo-inverse whatever its value; ``0``
        restores the minimum-norm pseudo-inverse for the others too. At most
        ``GAP_RIDGE_MAX`` (1e6).

    Attributes
    ----------
    supports_ : ndarray of shape (n_recordings, n_params)
        Task parameters of the training recordings.
    weights_ : ndarray of shape (n_recordings, n_basis, n_channels)
        RBF weights ``v_i`` of each recording (eq. 11).
    encoding_rmse_ : ndarray of shape (n_recordings, n_channels)
        RMS error of each recording's RBF encoding (units of ``y``).
    noise_var_weights_ : ndarray of shape (n_recordings, n_basis, n_channels)
        RBF weights of each recording's within-recording residual variance over progress
        (units of ``y`` squared; see :mod:`asm._lwr_spread`).
    bandwidth_ : ndarray of shape (n_params,)
        Kernel radius used per parameter (``inf``: the parameter had a single value).
    centers_, widths_ : ndarray of shape (n_basis,)
        Phase RBF centers and widths.
    n_features_in_, n_params_, n_outputs_, n_recordings_ : int
        Columns of ``X``, task parameters, channels and recordings seen in fit.
    feature_names_in_ : ndarray of str
        Column names of ``X`` (when it had them).

    Notes
    -----
    ``profile(params)(s)`` and ``predict`` accept progress ``s`` in ``[0, 1]`` only.

    ``predict(X, return_std=True)`` and ``profile(params, return_std=True)`` give the
    standard deviation of a new recording's sample about the prediction, per channel and
    per progress value: the weighted residual variance of the local fit (the recordings'
    samples about their own encodings, and their encodings about the local model, with the
    kernel weights of eq. 13; :mod:`asm._lwr_spread`). ``profile(params)`` itself stays the
    plain mean (no ``std`` attribute).

    Warnings (:class:`RBFEncodingWarning`) are given when a recording has fewer samples than
    basis functions or leaves part of the progress range uncovered (the message names the
    recording, its task parameters and the ``s`` range it covers; its weights are then
    regularised, see ``gap_ridge``: a splitter that cuts recordings, e.g. scikit-learn's
    default ``KFold``, is the usual cause -- use a group splitter,
    :mod:`asm.model_selection`), and when the data hold a single task condition
    (no generalization possible: every query gets that condition's profile).

    References
    ----------
    .. [1] A. Kramberger, A. Gams, B. Nemec, C. Schou, D. Chrysostomou, O. Madsen and A. Ude,
           "Transfer of contact skills to new environmental conditions", IEEE-RAS Humanoids 2016,
           pp. 668-675, §III-B, eqs. 4-13.

    Examples
    --------
    >>> import numpy as np
    >>> from asm import LWRRBFRegressor
    >>> from asm.lwr_rbf import GAP_RIDGE_MAX, N_BASIS_MAX
    >>> from asm.synthetic import insertion_like_wrench, make_insertion_like_library
    >>> X, y, depth = make_insertion_like_library(n_samples=80, random_state=0)
    >>> model = LWRRBFRegressor(n_basis=20).fit(X, y)
    >>> p = model.profile([0.09])  # a depth between two recordings
    >>> print(np.round(p(0.5)[2], 2), np.round(insertion_like_wrench(0.09, [0.5])[0, 2], 2))
    -8.75 -8.75
    >>> print(N_BASIS_MAX, GAP_RIDGE_MAX)
    10000 1000000.0
    """

    def __init__(
        self,
        n_basis: int = 50,
        bandwidth: Any = "auto",
        degree: int = 1,
        alpha_x: float = _LN100,
        overlap: float = 0.5,
        solver: str = "weights",
        out_of_range: str = "raise",
        rcond: float = 1e-8,
        gap_ridge: float = 1e-3,
    ) -> None:
        self.n_basis = n_basis
        self.bandwidth = bandwidth
        self.degree = degree
        self.alpha_x = alpha_x
        self.overlap = overlap
        self.solver = solver
        self.out_of_range = out_of_range
        self.rcond = rcond
        self.gap_ridge = gap_ridge

    # ------------------------------------------------------------------ validation
    def _check_hyper(self) -> None:
        if (
            not isinstance(self.n_basis, numbers.Integral)
            or isinstance(self.n_basis, bool)
            or not 1 <= self.n_basis <= N_BASIS_MAX
        ):
            raise ValueError(
                f"n_basis: expected an integer in [1, {N_BASIS_MAX}], got {self.n_basis!r}"
            )
        if not _is_one_of(self.degree, (0, 1)) or isinstance(self.degree, bool):
            raise ValueError(f"degree: expected 0 or 1, got {self.degree!r}")
        if not _positive_finite(self.alpha_x) or not _MIN_ALPHA_X <= self.alpha_x <= _MAX_ALPHA_X:
            raise ValueError(
                f"alpha_x: expected a number in [{_MIN_ALPHA_X:g}, {_MAX_ALPHA_X:g}] (the phase "
                f"exp(-alpha_x) at s = 1 must stay a normal float, and the basis functions "
                f"distinct), got {self.alpha_x!r}"
            )
        if not _positive_finite(self.overlap) or self.overlap >= 1:
            raise ValueError(f"overlap: expected a number in (0, 1), got {self.overlap!r}")
        if not _is_one_of(self.solver, ("weights", "profile")):
            raise ValueError(f"solver: expected 'weights' or 'profile', got {self.solver!r}")
        if not _is_one_of(self.out_of_range, OUT_OF_RANGE_MODES):
            raise ValueError(
                f"out_of_range: expected one of {OUT_OF_RANGE_MODES}, got {self.out_of_range!r}"
            )
        if not _positive_finite(self.rcond) or self.rcond >= 1:
            raise ValueError(f"rcond: expected a number in (0, 1), got {self.rcond!r}")
        g = self.gap_ridge
        if not (
            isinstance(g, numbers.Real)
            and not isinstance(g, bool)
            and (g == 0 or _positive_finite(g))
            and g <= GAP_RIDGE_MAX
        ):
            raise ValueError(
                f"gap_ridge: expected a number in [0, {GAP_RIDGE_MAX:g}], got {self.gap_ridge!r}"
            )

    # ------------------------------------------------------------------ fit
    @restore_on_error
    def fit(self, X: ArrayLike, y: ArrayLike) -> LWRRBFRegressor:
        """Encode every recording of the table as RBF weights (eqs. 8–11).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_params + 1)
            Task parameters, then progress ``s`` in ``[0, 1]`` last; recordings contiguous
            (see :mod:`asm.table`).
        y : array-like of shape (n_samples, n_channels) or (n_samples,)
            The wrench (N, N m) or any sensor channels.

        Returns
        -------
        self
        """
        self._check_hyper()
        Xa, ya, bounds = self._validate_fit_table(X, y)
        centres, widths = phase_rbf_basis(
            int(self.n_basis), float(self.alpha_x), float(self.overlap)
        )
        n_rec, N, C = len(bounds), int(self.n_basis), ya.shape[1]
        supports, rmse = np.empty((n_rec, self.n_params_)), np.empty((n_rec, C))
        weights = np.empty((n_rec, N, C))
        noise = np.empty((n_rec, N, C))
        gram = np.empty((n_rec, N, N)) if self.solver == "profile" else None
        rhs = np.empty((n_rec, N, C)) if self.solver == "profile" else None
        alpha = float(self.alpha_x)
        G1, L = unit_gram(centres, widths, alpha), smoothness_penalty(centres)
        for i, (a, b) in enumerate(bounds):
            supports[i] = Xa[a, :-1]
            s, Phi = Xa[a:b, -1], phase_rbf_design(Xa[a:b, -1], centres, widths, alpha)
            n_det = coverage(Phi, G1)
            if n_det == N or self.gap_ridge == 0:
                weights[i], rank, rmse[i] = encode_profile(
                    s, ya[a:b], centres, widths, alpha, rcond=float(self.rcond), design=Phi
                )
            else:  # part of the progress range uncovered: see asm._rbf_coverage
                weights[i], rmse[i] = encode_with_gaps(Phi, ya[a:b], L, float(self.gap_ridge))
                rank = n_det
            if min(rank, n_det) < N:
                warn_uncovered(i, (a, b), supports[i], s, min(rank, n_det), N, self.gap_ridge)
            gaps = n_det < N and self.gap_ridge > 0
            noise[i] = noise_variance_weights(
                Phi, ya[a:b], weights[i], rank, L if gaps else None, float(self.gap_ridge)
            )
            if gram is not None:
                gram[i] = Phi.T @ Phi
                if n_det < N and self.gap_ridge > 0:
                    gram[i] += float(self.gap_ridge) * len(s) * (L.T @ L)
                rhs[i] = Phi.T @ ya[a:b]
        if self.n_params_ > 0 and np.unique(supports, axis=0).shape[0] == 1:
            warnings.warn(
                "X: the data hold a single task condition; the model cannot generalize and "
                "returns that condition's profile for every query within the bandwidth",
                RBFEncodingWarning,
                stacklevel=2,
            )
        self.bandwidth_ = check_radius(resolve_bandwidth(self.bandwidth, supports))
        self.supports_, self.weights_, self.encoding_rmse_ = supports, weights, rmse
        self.centers_, self.widths_ = centres, widths
        self.noise_var_weights_ = noise
        if gram is not None:
            self.gram_ = gram
            self.rhs_ = rhs
        return self

    # ------------------------------------------------------------------ generalization
    def kernel_weights(self, params: ArrayLike) -> NDArray[np.float64]:
        """Equivalent-kernel weights ``l_i`` of the recordings at a query (solver "weights").

        Parameters
        ----------
        params : array-like of shape (n_params,)

        Returns
        -------
        ndarray of shape (n_recordings,)
            The generalized RBF weights are ``sum_i l_i weights_[i]``.
        """
        check_is_fitted(self)
        h = self._check_query(params)
        return lwr_weights(
            h, self.supports_, self.bandwidth_, degree=self.degree, out_of_range=self.out_of_range
        )

    def generalize(self, params: ArrayLike) -> NDArray[np.float64]:
        """RBF weights for a new query (Kramberger et al. 2016, eqs. 7 and 12).

        Parameters
        ----------
        params : array-like of shape (n_params,)
            Task parameters of the query (units of the training data).

        Returns
        -------
        ndarray of shape (n_basis, n_channels)

        Raises
        ------
        ValueError
            If the query has the wrong size, is not finite, or lies outside every kernel
            with ``out_of_range="raise"``.
        """
        self._require_fitted()
        return self._generalize(self._check_query(params))

    def _generalize(self, h: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.solver == "profile":
            return self._generalize_profile(h)
        flat = self.weights_.reshape(self.weights_.shape[0], -1)
        if self.n_params_ == 1:
            # plain-Python kernel weights: a few µs for a library of a few recordings
            lw = lwr_weights_1d(
                float(h[0]),
                self.supports_[:, 0].tolist(),
                1.0 / float(self.bandwidth_[0]),
                self.degree,
                self.out_of_range,
            )
        else:
            lw = lwr_weights(
                h,
                self.supports_,
                self.bandwidth_,
                degree=self.degree,
                out_of_range=self.out_of_range,
            )
        return np.dot(lw, flat).reshape(self.weights_.shape[1:])

    def _generalize_profile(self, h: NDArray[np.float64]) -> NDArray[np.float64]:
        p = self.n_params_
        if p:
            D = (self.supports_ - h) / self.bandwidth_
            dist = np.sqrt(np.einsum("ij,ij->i", D, D))
            u = np.maximum(1.0 - dist**3, 0.0)
            K = u**3
        else:
            D = np.zeros((self.supports_.shape[0], 0))
            dist = np.zeros(self.supports_.shape[0])
            K = np.ones(self.supports_.shape[0])
        if not K.sum() > 0:
            # reuse the error / nearest logic of the kernel module
            lw = lwr_weights(
                h, self.supports_, self.bandwidth_, degree=0, out_of_range=self.out_of_range
            )
            K = lw
        active = K > 0
        K, D = K[active], D[active]
        A, R = self.gram_[active], self.rhs_[active]
        N, C = self.weights_.shape[1:]
        if self.degree == 0 or p == 0:
            M = np.einsum("i,ijk->jk", K, A)
            r = np.einsum("i,ijk->jk", K, R)
            return _min_norm_solve(M, r)
        # locally linear in h, centred at the kernel-weighted mean offset:
        # v(h') = a + sum_j B_j (d_j - dbar_j); prediction at the query (d = 0)
        w = K / K.sum()
        dbar = w @ D
        Z = np.column_stack([np.ones(D.shape[0]), D - dbar])  # (n, 1 + p)
        q = Z.shape[1]
        M = np.einsum("i,ia,ib,ijk->ajbk", K, Z, Z, A).reshape(q * N, q * N)
        r = np.einsum("i,ia,ijc->ajc", K, Z, R).reshape(q * N, C)
        sol = _min_norm_solve(M, r).reshape(q, N, C)
        return sol[0] - np.einsum("j,jnc->nc", dbar, sol[1:])

    def _make_profile(self, h: NDArray[np.float64]) -> ProfileFn:
        return rbf_profile(self._generalize(h), self.centers_, self.widths_, float(self.alpha_x))

    def _make_spread(self, h: NDArray[np.float64]) -> MeanStd:
        if not hasattr(self, "noise_var_weights_"):
            raise ValueError(
                "return_std: this LWRRBFRegressor was loaded from a file saved before the "
                "spread was stored (2026-12-25); fit it again to get return_std=True"
            )
        active, w, G, c = spread_terms(
            h, self.supports_, self.bandwidth_, self.weights_, int(self.degree), self.out_of_range
        )
        basis = (self.centers_, self.widths_, float(self.alpha_x))
        return MeanStd(
            self._make_profile(h), self.noise_var_weights_[active], G * np.sqrt(c), w, basis
        )

    # ------------------------------------------------------------------ persistence
    def _get_state(self) -> tuple[dict[str, np.ndarray], dict]:
        arrays, meta = self._base_state()
        arrays["supports_"] = self.supports_
        arrays["weights_"] = self.weights_
        arrays["encoding_rmse_"] = self.encoding_rmse_
        if hasattr(self, "noise_var_weights_"):  # absent when loaded from an earlier file
            arrays["noise_var_weights_"] = self.noise_var_weights_
        arrays["bandwidth_finite"] = np.where(np.isinf(self.bandwidth_), 1.0, self.bandwidth_)
        arrays["bandwidth_isinf"] = np.isinf(self.bandwidth_)
        if self.solver == "profile":
            arrays["gram_"] = self.gram_
            arrays["rhs_"] = self.rhs_
        return arrays, meta

    @classmethod
    def _from_state(cls, arrays: dict[str, np.ndarray], meta: dict) -> LWRRBFRegressor:
        """Rebuild a fitted model, validated as strictly as :meth:`fit` validates its input.

        The hyper-parameters pass :meth:`fit`'s checks; the supports are bounded by
        :data:`asm._checks.MAGNITUDE_MAX`, the RBF weights (and the Gram matrices of
        ``solver="profile"``) by :data:`asm._checks.WEIGHT_MAX`; the kernel radius must be the one
        ``fit`` computes from the supports and ``bandwidth``; the profile of every recording
        must be finite on ``[0, 1]`` (:func:`asm._profile_base.check_profile_output`).
        """
        est = cls._base_from_state(meta)
        est._check_hyper()
        n_rec, p, C, N = est.n_recordings_, est.n_params_, est.n_outputs_, int(est.n_basis)
        est.supports_ = require_shape(arrays, "supports_", (n_rec, p))
        w = require_array(arrays, "weights_", ndim=3)
        if w.shape[1] != N:
            raise ValueError(
                f"path: array 'weights_' holds {w.shape[1]} basis functions per recording; "
                f"the hyper-parameter n_basis is {N}"
            )
        est.weights_ = require_shape(arrays, "weights_", (n_rec, N, C), bound=WEIGHT_MAX)
        est.encoding_rmse_ = require_shape(arrays, "encoding_rmse_", (n_rec, C))
        if np.any(est.encoding_rmse_ < 0):
            raise ValueError("path: array 'encoding_rmse_' must be >= 0")
        bw = require_shape(arrays, "bandwidth_finite", (p,))
        isinf = require_shape(arrays, "bandwidth_isinf", (p,)).astype(bool)
        if np.any(bw <= 0):
            raise ValueError("path: bandwidth must be positive")
        est.bandwidth_ = np.where(isinf, np.inf, bw)
        if not np.array_equal(est.bandwidth_, resolve_bandwidth(est.bandwidth, est.supports_)):
            raise ValueError(
                "path: array 'bandwidth_finite' is not the kernel radius fit computes from "
                "'supports_' and the bandwidth hyper-parameter"
            )
        if "noise_var_weights_" in arrays:  # absent from files saved before 2026-12-25
            est.noise_var_weights_ = require_shape(
                arrays, "noise_var_weights_", (n_rec, N, C), bound=WEIGHT_MAX
            )
        if est.solver == "profile":
            est.gram_ = require_shape(arrays, "gram_", (n_rec, N, N), bound=WEIGHT_MAX)
            est.rhs_ = require_shape(arrays, "rhs_", (n_rec, N, C), bound=WEIGHT_MAX)
        est.centers_, est.widths_ = phase_rbf_basis(N, float(est.alpha_x), float(est.overlap))
        check_profile_output(est)
        return est


def _min_norm_solve(M: NDArray[np.float64], r: NDArray[np.float64]) -> NDArray[np.float64]:
    """Solve the symmetric positive semi-definite system ``M v = r`` (minimum norm)."""
    evals, evecs = np.linalg.eigh(M)
    keep = evals > evals.max() * 1e-12 if evals.max() > 0 else np.zeros_like(evals, bool)
    V = evecs[:, keep]
    return V @ ((V.T @ r) / evals[keep][:, None])


def _positive_finite(v: Any) -> bool:
    if not isinstance(v, numbers.Real) or isinstance(v, bool):
        return False
    try:
        f = float(v)
    except OverflowError:  # an int beyond the float range
        return False
    return math.isfinite(f) and f > 0


def _is_one_of(value: Any, choices: tuple) -> bool:
    """Whether ``value`` is a plain int or str equal to one of ``choices`` (arrays are not)."""
    return isinstance(value, int | str | np.integer) and any(value == c for c in choices)
