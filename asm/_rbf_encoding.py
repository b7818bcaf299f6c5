r"""The phase RBF encoding of one profile (Kramberger et al. 2016, §III-B, eqs. 4-11, 20).

A wrench profile over the progress ``s`` is written as a normalised radial-basis-function
expansion over the DMP phase ``x = exp(-alpha_x s)``, multiplied by the phase (eqs. 4-5):
:func:`phase_rbf_basis` places the basis (eq. 20), :func:`phase_rbf_design` builds the
system matrix of a recording (eq. 9), :func:`encode_profile` finds its weights by the
pseudo-inverse (eqs. 8-11) and :func:`rbf_profile` evaluates the expansion fast (eq. 4).
:class:`asm.lwr_rbf.LWRRBFRegressor` generalizes the weights over task parameters; these
functions are re-exported by :mod:`asm.lwr_rbf`, their public home.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm import _control_kernels as _ck
from asm._profile_base import ProfileFn, progress_array, progress_error

__all__ = ["encode_profile", "phase_rbf_basis", "phase_rbf_design", "rbf_profile"]

# exp of very negative numbers hits the slow subnormal path; exp(-700) ~ 1e-304 is already
# negligible against the nearest basis function
EXP_FLOOR = -700.0


def phase_rbf_basis(
    n_basis: int, alpha_x: float, overlap: float = 0.5
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Place the phase RBFs evenly in time (Kramberger et al. 2016, eq. 20).

    Parameters
    ----------
    n_basis : int
        Number of basis functions ``N``.
    alpha_x : float
        Decay constant of the canonical system ``tau dx/dt = -alpha_x x``.
    overlap : float, default=0.5
        Value of each basis function at the neighbouring centre, in ``(0, 1)`` (the
        convention of :class:`asm.DMP`).

    Returns
    -------
    centres : ndarray of shape (n_basis,)
        ``c_k = exp(-alpha_x k / (N - 1))`` (phase units; ``c = 1`` when ``N = 1``).
    widths : ndarray of shape (n_basis,)
        ``h_k = -ln(overlap) / (c_{k+1} - c_k)^2`` (the last repeats the previous one);
        ``1`` when ``N = 1``.

    References
    ----------
    .. [1] A. Kramberger, A. Gams, B. Nemec, C. Schou, D. Chrysostomou, O. Madsen and A. Ude,
           "Transfer of contact skills to new environmental conditions", IEEE-RAS Humanoids 2016,
           pp. 668-675, eq. 20 (basis centres and widths).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.lwr_rbf import phase_rbf_basis
    >>> centres, widths = phase_rbf_basis(5, alpha_x=np.log(100.0))
    >>> print(np.round(centres, 3), widths.shape)
    [1.    0.316 0.1   0.032 0.01 ] (5,)
    """
    if n_basis == 1:
        return np.ones(1), np.ones(1)
    centres = np.exp(-alpha_x * np.linspace(0.0, 1.0, n_basis))
    gaps = np.diff(centres)
    widths = np.append(-math.log(overlap) / gaps**2, -math.log(overlap) / gaps[-1] ** 2)
    return centres, widths


def phase_rbf_design(
    s: ArrayLike, centres: NDArray[np.float64], widths: NDArray[np.float64], alpha_x: float
) -> NDArray[np.float64]:
    """System matrix of Kramberger et al. 2016, eq. 9 at progress values ``s``.

    Parameters
    ----------
    s : array-like of shape (T,)
        Progress ``t / tau``; the phase is ``x = exp(-alpha_x s)``.
    centres, widths : ndarray of shape (n_basis,)
        From :func:`phase_rbf_basis`.
    alpha_x : float
        Canonical-system decay constant.

    Returns
    -------
    ndarray of shape (T, n_basis)
        Row ``j``: ``Psi_k(x_j) x_j / sum_l Psi_l(x_j)``.

    References
    ----------
    .. [1] A. Kramberger, A. Gams, B. Nemec, C. Schou, D. Chrysostomou, O. Madsen and A. Ude,
           "Transfer of contact skills to new environmental conditions", IEEE-RAS Humanoids 2016,
           pp. 668-675, §III-B, eq. 9.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.lwr_rbf import phase_rbf_basis, phase_rbf_design
    >>> centres, widths = phase_rbf_basis(5, alpha_x=np.log(100.0))
    >>> G = phase_rbf_design([0.0, 0.5, 1.0], centres, widths, np.log(100.0))
    >>> print(G.shape)
    (3, 5)
    """
    x = np.exp(-alpha_x * np.asarray(s, dtype=np.float64).reshape(-1))
    d = x[:, None] - centres
    P = np.exp(np.maximum(-widths * (d * d), EXP_FLOOR))
    return P * (x / P.sum(axis=1))[:, None]


def encode_profile(
    s: ArrayLike,
    f: ArrayLike,
    centres: NDArray[np.float64],
    widths: NDArray[np.float64],
    alpha_x: float,
    *,
    rcond: float = 1e-8,
    design: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.float64], int, NDArray[np.float64]]:
    """RBF weights of one recording by the pseudo-inverse (Kramberger et al. 2016, eq. 11).

    Parameters
    ----------
    s : array-like of shape (T,)
        Progress values of the recording.
    f : array-like of shape (T, n_channels)
        The recorded channels (e.g. the wrench).
    centres, widths : ndarray of shape (n_basis,)
        Basis from :func:`phase_rbf_basis`.
    alpha_x : float
        Canonical-system decay constant.
    rcond : float, default=1e-8
        Singular values below ``rcond`` times the largest are treated as zero (the
        minimum-norm solution for basis functions the recording does not excite).
    design : ndarray of shape (T, n_basis), optional
        :func:`phase_rbf_design` of ``s``, if already computed.

    Returns
    -------
    weights : ndarray of shape (n_basis, n_channels)
    rank : int
        Numerical rank of the system matrix (``< n_basis``: some weights are not determined
        by the data and were set by the minimum-norm rule).
    rmse : ndarray of shape (n_channels,)
        Root-mean-square encoding error per channel (units of ``f``).

    References
    ----------
    .. [1] A. Kramberger, A. Gams, B. Nemec, C. Schou, D. Chrysostomou, O. Madsen and A. Ude,
           "Transfer of contact skills to new environmental conditions", IEEE-RAS Humanoids 2016,
           pp. 668-675, §III-B, eqs. 8-11.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.lwr_rbf import encode_profile, phase_rbf_basis
    >>> alpha_x = np.log(100.0)
    >>> centres, widths = phase_rbf_basis(10, alpha_x)
    >>> s = np.linspace(0.0, 1.0, 100)
    >>> w, rank, residual = encode_profile(s, np.sin(np.pi * s)[:, None], centres, widths, alpha_x)
    >>> print(w.shape, rank)
    (10, 1) 10
    """
    Phi = phase_rbf_design(s, centres, widths, alpha_x) if design is None else design
    F = np.asarray(f, dtype=np.float64)
    V, _, rank, _ = np.linalg.lstsq(Phi, F, rcond=rcond)
    resid = Phi @ V - F
    return V, int(rank), np.sqrt(np.mean(resid * resid, axis=0))


def rbf_profile(
    weights: NDArray[np.float64],
    centres: NDArray[np.float64],
    widths: NDArray[np.float64],
    alpha_x: float,
) -> ProfileFn:
    """Fast evaluator of eq. 4 for fixed RBF weights.

    Parameters
    ----------
    weights : ndarray of shape (n_basis, n_channels)
    centres, widths : ndarray of shape (n_basis,)
    alpha_x : float

    Returns
    -------
    callable
        ``p(s)``: scalar ``s`` -> ``(n_channels,)``, array ``(m,)`` -> ``(m, n_channels)``.
        ``s`` outside ``[0, 1]``, NaN, inf or complex raises a ``ValueError`` naming ``s``
        (one comparison per scalar call; see :mod:`asm._profile_base`). A scalar is
        evaluated by :func:`asm._control_kernels.rbf_profile_at` (compiled with numba when
        installed), an array by matrix products.

    References
    ----------
    .. [1] A. Kramberger, A. Gams, B. Nemec, C. Schou, D. Chrysostomou, O. Madsen and A. Ude,
           "Transfer of contact skills to new environmental conditions", IEEE-RAS Humanoids 2016,
           pp. 668-675, §III-B, eq. 4.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.lwr_rbf import encode_profile, phase_rbf_basis, rbf_profile
    >>> alpha_x = np.log(100.0)
    >>> centres, widths = phase_rbf_basis(10, alpha_x)
    >>> s = np.linspace(0.0, 1.0, 100)
    >>> w, _, _ = encode_profile(s, np.sin(np.pi * s)[:, None], centres, widths, alpha_x)
    >>> p = rbf_profile(w, centres, widths, alpha_x)
    >>> print(np.round(p(0.5), 2))
    [1.01]
    """
    n_ch = weights.shape[1]
    # one matrix product gives numerator and denominator of eq. 4
    VA = np.ascontiguousarray(np.column_stack([weights, np.ones(weights.shape[0])]))
    c = np.ascontiguousarray(centres, dtype=np.float64)
    nh = np.ascontiguousarray(-widths, dtype=np.float64)
    # -h (x - c)^2 = [x^2, x, 1] @ Q: the exponents of many s values by one matrix product
    Q = np.ascontiguousarray(np.vstack([-widths, 2.0 * widths * centres, -widths * centres**2]))
    nalpha = -float(alpha_x)
    np_exp = np.exp
    np_max = np.maximum

    def p(s: Any) -> NDArray[np.float64]:
        if isinstance(s, float | int):
            if not 0.0 <= s <= 1.0:  # False for NaN too
                raise progress_error(s)
            r = np.empty(n_ch)
            _ck.rbf_profile_at(float(s), nalpha, c, nh, VA, r)
            return r
        s = progress_array(s)
        x = np_exp(nalpha * s)
        Z = np.empty((*x.shape, 3))
        Z[..., 0] = x * x
        Z[..., 1] = x
        Z[..., 2] = 1.0
        E = Z @ Q
        # exp of very negative numbers hits the slow subnormal path; exp(-700) ~ 1e-304 is
        # already negligible against the nearest basis function
        np_max(E, EXP_FLOOR, out=E)
        np_exp(E, out=E)
        out = E @ VA
        return out[..., :n_ch] * (x[..., None] / out[..., n_ch:])

    return p
