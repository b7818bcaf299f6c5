r"""The spread of LWR-RBF: the weighted residual variance of the local fit.

:class:`asm.lwr_rbf.LWRRBFRegressor` answers ``predict(X, return_std=True)`` and
``profile(params, return_std=True)`` with the standard deviation, per channel and per
progress value, of a new recording's sample about the generalized profile, estimated from the
residuals of the local fit at the query ``h``. The residual of recording ``i`` at progress
``s`` splits into two parts, estimated apart:

- **within the recording**: its samples about its own RBF encoding (eq. 11), ``e_i(t) =
  y_i(t) - f_i(s_t)``. Their squares, scaled by the degrees of freedom of the encoding
  ``T_i / (T_i - rank_i)``, are encoded over the same phase basis at fit time, a variance
  profile ``nu_i(s)`` (clipped at 0 where the smooth fit dips below);
- **between the recordings**: the encoded profiles about the local model evaluated at their
  own task parameters, ``g_i(s) = f_i(s) - sum_j H_ij f_j(s)``, ``H`` the hat matrix of the
  kernel-weighted least squares at ``h`` (tricube kernel of eq. 13, locally linear for
  ``degree=1``).

With the normalised kernel weights ``w_i`` at ``h``,

.. math:: \sigma^2(h, s) = \sum_i w_i \Big(\nu_i(s) + \frac{g_i(s)^2}{1 - \sum_j w_j H_{jj}}
          \Big),

where the divisor makes the between-recording term unbiased for a spread that is constant
over the kernel (``E[r^T W r] = sigma^2 tr(W (I - H))`` for weighted least squares). When
the local model interpolates the active recordings (two recordings and ``degree=1``: ``sum_j
w_j H_jj = 1``) the between-recording spread cannot be estimated and that term is 0; the
within-recording term remains. The hat matrix is that of the kernel weights
(``solver="weights"``), for ``solver="profile"`` too. Heteroscedastic noise (a spread that
changes with the task parameters or the progress) is recovered as its kernel-weighted mean
over the neighbouring recordings, smoothed over ``s`` by the phase basis.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from asm._profile_base import progress_array, progress_error
from asm._rbf_coverage import encode_with_gaps
from asm._rbf_encoding import phase_rbf_design
from asm.kernels import lwr_weights

__all__ = ["MeanStd", "noise_variance_weights", "spread_terms"]

#: Degrees of freedom (as a share of the kernel weight) below which the between-recording
#: spread is not estimated.
_MIN_DOF = 1e-9


def noise_variance_weights(
    Phi: NDArray[np.float64],
    y: NDArray[np.float64],
    weights: NDArray[np.float64],
    rank: int,
    L: NDArray[np.float64] | None,
    mu: float,
) -> NDArray[np.float64]:
    """RBF weights of one recording's within-recording variance profile ``nu_i(s)``.

    Parameters
    ----------
    Phi : ndarray of shape (T, n_basis)
        The recording's system matrix (eq. 9).
    y : ndarray of shape (T, n_channels)
        Its samples (units of ``y``).
    weights : ndarray of shape (n_basis, n_channels)
        Its RBF encoding (eq. 11).
    rank : int
        Weight directions the recording determines (the encoding's degrees of freedom).
    L : ndarray of shape (m, n_basis) or None
        Smoothness penalty for a recording that leaves part of the progress uncovered
        (:func:`asm._rbf_coverage.smoothness_penalty`), else ``None``.
    mu : float
        Its weight (``gap_ridge``).

    Returns
    -------
    ndarray of shape (n_basis, n_channels)
        Weights of the squared residuals' smooth fit (units of ``y`` squared).
    """
    T = Phi.shape[0]
    e = y - Phi @ weights
    dof = T / (T - rank) if T > rank else 1.0
    target = e * e * dof
    if L is not None and mu > 0:
        return encode_with_gaps(Phi, target, L, mu)[0]
    # QR with pivoting: a third of the cost of numpy's SVD-based lstsq (gelsd); a variance
    # profile needs no minimum-norm refinement
    return scipy.linalg.lstsq(Phi, target, cond=1e-8, lapack_driver="gelsy", check_finite=False)[0]


def _hat_matrix(w: NDArray[np.float64], D: NDArray[np.float64], degree: int) -> NDArray[np.float64]:
    """Hat matrix ``H`` (active recordings) of the weighted local fit with weights ``w``."""
    n = w.shape[0]
    if degree == 0 or D.shape[1] == 0:
        return np.broadcast_to(w, (n, n)).copy()
    Z = np.column_stack([np.ones(n), D])
    A = (Z * w[:, None]).T @ Z
    return Z @ np.linalg.pinv(A, rcond=1e-10, hermitian=True) @ (Z * w[:, None]).T


def spread_terms(
    h: NDArray[np.float64],
    supports: NDArray[np.float64],
    bandwidth: NDArray[np.float64],
    weights: NDArray[np.float64],
    degree: int,
    out_of_range: str,
) -> tuple[NDArray[np.intp], NDArray[np.float64], NDArray[np.float64], float]:
    """Compute the parts of ``sigma^2(h, s)`` that do not depend on ``s``.

    Parameters
    ----------
    h : ndarray of shape (n_params,)
        The query.
    supports : ndarray of shape (n_recordings, n_params)
        The recordings' task parameters.
    bandwidth : ndarray of shape (n_params,)
        Kernel radius per parameter (``inf``: ignored).
    weights : ndarray of shape (n_recordings, n_basis, n_channels)
        The recordings' RBF weights.
    degree : {0, 1}
        Degree of the local model.
    out_of_range : {"raise", "nearest"}
        As :func:`asm.kernels.lwr_weights`.

    Returns
    -------
    active : ndarray of int
        The recordings with a positive kernel weight.
    w : ndarray of shape (n_active,)
        Their normalised kernel weights.
    G : ndarray of shape (n_active, n_basis, n_channels)
        RBF weights of ``g_i``, the recordings' profiles minus the local model at their
        parameters.
    c : float
        ``1 / (1 - sum_j w_j H_jj)``, or 0 when the local model has no degree of freedom left.
    """
    w_all = lwr_weights(h, supports, bandwidth, degree=0, out_of_range=out_of_range)
    active = np.flatnonzero(w_all > 0)
    w = w_all[active]
    finite = np.isfinite(bandwidth)
    D = ((supports[active] - h) / np.where(finite, bandwidth, 1.0))[:, finite]
    H = _hat_matrix(w, D, degree)
    V = weights[active]
    G = V - np.einsum("ij,jnc->inc", H, V)
    dof = 1.0 - float(w @ np.diag(H))
    return active, w, G, (1.0 / dof if dof > _MIN_DOF else 0.0)


class MeanStd:
    """``p(s) -> (mean, std)`` of LWR-RBF at fixed task parameters (``s`` in ``[0, 1]``).

    Parameters
    ----------
    mean : callable
        The generalized profile ``p(s)`` (:func:`asm._rbf_encoding.rbf_profile`).
    noise : ndarray of shape (n_active, n_basis, n_channels)
        RBF weights of the active recordings' within-recording variance profiles.
    between : ndarray of shape (n_active, n_basis, n_channels)
        RBF weights of ``g_i`` (see :func:`spread_terms`), already scaled by ``sqrt(c)``.
    w : ndarray of shape (n_active,)
        Normalised kernel weights.
    basis : tuple
        ``(centers, widths, alpha_x)`` of the phase basis.

    Notes
    -----
    A scalar ``s`` gives two arrays of shape ``(n_channels,)``, an array of shape ``(m,)``
    two of shape ``(m, n_channels)``; the standard deviation is in the units of ``y``.
    """

    def __init__(
        self,
        mean: Callable[[Any], NDArray[np.float64]],
        noise: NDArray[np.float64],
        between: NDArray[np.float64],
        w: NDArray[np.float64],
        basis: tuple[NDArray[np.float64], NDArray[np.float64], float],
    ) -> None:
        self.mean = mean
        self._noise = np.einsum("i,inc->nc", w, noise)
        self._between = between
        self._w = w
        self._basis = basis

    def __call__(self, s: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Mean and standard deviation at progress ``s``."""
        scalar = isinstance(s, float | int)
        if scalar and not 0.0 <= s <= 1.0:  # False for NaN too
            raise progress_error(s)
        sa = np.atleast_1d(progress_array(s))
        Phi = phase_rbf_design(sa.reshape(-1), *self._basis)
        var = np.maximum(Phi @ self._noise, 0.0)
        for wi, Gi in zip(self._w, self._between, strict=True):
            g = Phi @ Gi
            var += wi * g * g
        std = np.sqrt(var).reshape(*sa.shape, -1)
        mean = np.asarray(self.mean(sa))
        if scalar or np.ndim(s) == 0:
            return mean.reshape(-1), std.reshape(-1)
        return mean, std

    def std(self, s: Any) -> NDArray[np.float64]:
        """Return the standard deviation at progress ``s``."""
        return self(s)[1]
