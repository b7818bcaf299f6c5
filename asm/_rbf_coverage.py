r"""How well a recording determines its RBF weights, and a bounded fit where it does not.

A recording that covers only part of the progress range ``[0, 1]`` (a cross-validation fold
that cut it in the middle, a recording that stops early) leaves some RBF weights of
:mod:`asm.lwr_rbf` undetermined or nearly so. The pseudo-inverse of Kramberger et al. 2016,
eq. 11, then returns weights of ``1e6`` N or more on the barely excited basis functions and
the generalized profile explodes. Two pieces here keep that bounded:

:func:`coverage`
    The *relative excitation* of the weights: the generalized eigenvalues ``lambda`` of
    ``Phi^T Phi u = lambda G_T u``, ``G_T`` the Gram matrix of a recording with the same
    number of samples ``T`` spread evenly over ``[0, 1]``. A recording sampled evenly over
    the whole range has every ``lambda = 1`` (to rounding); ``lambda`` near 0 marks a weight
    direction the data do not see. The recording *determines* the directions with
    ``lambda >= COVERAGE_THRESHOLD`` (``1e-3``: excited at least a thousandth as much as by
    an even recording; error amplification at most ``1 / sqrt(1e-3) ~ 32`` times).
:func:`encode_with_gaps`
    For a recording that leaves a direction undetermined, the Tikhonov-regularised weights

    .. math:: \min_v \|\Phi v - f\|^2 + \mu T \|L v\|^2, \qquad
              (L v)_k = c_{k+1} v_{k+1} - c_k v_k,

    ``c_k`` the phase centres. ``c_k v_k`` is the profile near the ``k``-th centre (eq. 4),
    so the term penalises the profile's steps between neighbouring centres: across an
    uncovered stretch the profile is continued at the value of its covered edge, in the
    units and range of the data. ``mu`` (``gap_ridge`` of :class:`asm.lwr_rbf.
    LWRRBFRegressor`, default ``1e-3``) is per sample, so it weighs the same against the
    data whatever the recording's length.

A recording that determines every direction is encoded by the plain pseudo-inverse, exactly
as before: the regularisation never touches a fit on recordings that cover the range.
"""

from __future__ import annotations

import warnings

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from asm._rbf_encoding import phase_rbf_design

__all__ = [
    "COVERAGE_THRESHOLD",
    "RBFEncodingWarning",
    "coverage",
    "encode_with_gaps",
    "smoothness_penalty",
    "unit_gram",
    "warn_uncovered",
]

#: Smallest relative excitation (against an even recording of the same length) of a weight
#: direction the data are said to determine.
COVERAGE_THRESHOLD = 1e-3


class RBFEncodingWarning(UserWarning):
    """A recording does not determine all RBF weights (too few or badly spread samples).

    Examples
    --------
    >>> import numpy as np
    >>> import warnings
    >>> from asm import LWRRBFRegressor
    >>> from asm.lwr_rbf import RBFEncodingWarning
    >>> X = np.column_stack([np.zeros(5), np.linspace(0.0, 0.2, 5)])  # progress only up to 0.2
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     _ = LWRRBFRegressor(n_basis=20).fit(X, np.ones((5, 1)))
    >>> any(issubclass(w.category, RBFEncodingWarning) for w in caught)
    True
    """


def coverage(Phi: NDArray[np.float64], unit_gram: NDArray[np.float64]) -> int:
    """Count the weight directions a recording determines (relative excitation >= threshold).

    Parameters
    ----------
    Phi : ndarray of shape (T, n_basis)
        The recording's system matrix (Kramberger et al. 2016, eq. 9).
    unit_gram : ndarray of shape (n_basis, n_basis)
        ``R^T R / M`` of an even grid of ``M`` progress values over ``[0, 1]``
        (:func:`unit_gram`), positive definite.

    Returns
    -------
    int
        Number of generalized eigenvalues ``>= COVERAGE_THRESHOLD``; ``n_basis`` for a
        recording spread over the whole progress range.

    Examples
    --------
    >>> import math, numpy as np
    >>> from asm.lwr_rbf import phase_rbf_basis, phase_rbf_design
    >>> c, w = phase_rbf_basis(10, math.log(100))
    >>> G = unit_gram(c, w, math.log(100))
    >>> coverage(phase_rbf_design(np.linspace(0, 1, 200), c, w, math.log(100)), G)
    10
    >>> coverage(phase_rbf_design(np.linspace(0.5, 1, 100), c, w, math.log(100)), G) < 10
    True
    """
    T = Phi.shape[0]
    lam = scipy.linalg.eigh(Phi.T @ Phi, T * unit_gram, eigvals_only=True)
    return int(np.sum(lam >= COVERAGE_THRESHOLD))


def unit_gram(
    centres: NDArray[np.float64], widths: NDArray[np.float64], alpha_x: float
) -> NDArray[np.float64]:
    """Gram matrix per sample of an even recording over ``[0, 1]`` (shape (n_basis, n_basis)).

    Parameters
    ----------
    centres, widths : ndarray of shape (n_basis,)
        The phase basis (:func:`asm.lwr_rbf.phase_rbf_basis`).
    alpha_x : float
        Canonical-system decay constant.

    Returns
    -------
    ndarray of shape (n_basis, n_basis)
        ``R^T R / M`` on ``M = max(2000, 40 n_basis)`` even progress values.
    """
    M = max(2000, 40 * centres.shape[0])
    R = phase_rbf_design(np.linspace(0.0, 1.0, M), centres, widths, alpha_x)
    return (R.T @ R) / M


def smoothness_penalty(centres: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return ``L`` with ``(L v)_k = c_{k+1} v_{k+1} - c_k v_k``, shape (n_basis - 1, n_basis).

    Parameters
    ----------
    centres : ndarray of shape (n_basis,)
        Phase centres ``c_k``.

    Returns
    -------
    ndarray of shape (max(n_basis - 1, 1), n_basis)
        Steps of the profile between neighbouring centres; for one basis function, ``c_0``
        itself (a plain ridge).
    """
    N = centres.shape[0]
    if N == 1:
        return centres.reshape(1, 1).copy()
    return np.diff(np.eye(N), axis=0) * centres[None, :]


def encode_with_gaps(
    Phi: NDArray[np.float64],
    F: NDArray[np.float64],
    L: NDArray[np.float64],
    mu: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Regularised RBF weights of a recording that leaves part of the progress uncovered.

    Parameters
    ----------
    Phi : ndarray of shape (T, n_basis)
        System matrix of the recording.
    F : ndarray of shape (T, n_channels)
        Its channels (units of the data, e.g. N).
    L : ndarray of shape (m, n_basis)
        From :func:`smoothness_penalty`.
    mu : float
        Regularisation weight per sample (dimensionless, > 0).

    Returns
    -------
    weights : ndarray of shape (n_basis, n_channels)
    rmse : ndarray of shape (n_channels,)
        RMS encoding error per channel over the recording's samples (units of ``F``).

    Examples
    --------
    >>> import math, numpy as np
    >>> from asm.lwr_rbf import phase_rbf_basis, phase_rbf_design
    >>> c, w = phase_rbf_basis(10, math.log(100))
    >>> s = np.linspace(0.5, 1, 100)
    >>> V, _ = encode_with_gaps(phase_rbf_design(s, c, w, math.log(100)),
    ...                         np.full((100, 1), 5.0), smoothness_penalty(c), 1e-3)
    >>> F0 = phase_rbf_design([0.0], c, w, math.log(100)) @ V  # the uncovered start
    >>> bool(abs(F0[0, 0] - 5.0) < 1.5)  # the value at the covered edge, held
    True
    """
    T = Phi.shape[0]
    A = np.vstack([Phi, np.sqrt(mu * T) * L])
    B = np.vstack([F, np.zeros((L.shape[0], F.shape[1]))])
    V, *_ = np.linalg.lstsq(A, B, rcond=None)
    resid = Phi @ V - F
    return V, np.sqrt(np.mean(resid * resid, axis=0))


def warn_uncovered(
    i: int, rows: tuple[int, int], params: NDArray, s: NDArray, n_det: int, N: int, mu: float
) -> None:
    """Warn that recording ``i`` does not determine all its RBF weights, and say what to do.

    Parameters
    ----------
    i : int
        Index of the recording in the table.
    rows : (int, int)
        Its half-open row range.
    params : ndarray of shape (n_params,)
        Its task parameters.
    s : ndarray of shape (T,)
        Its progress values.
    n_det, N : int
        Weight directions it determines, and the number of basis functions.
    mu : float
        ``gap_ridge`` (0: the minimum-norm rule was used).
    """
    how = "regularised (gap_ridge)" if mu > 0 else "set by the minimum-norm rule"
    warnings.warn(
        f"recording {i} (task parameters {np.round(params, 6).tolist()}, rows {rows[0]}.."
        f"{rows[1] - 1}, s in [{s.min():.3g}, {s.max():.3g}]) determines only {n_det} of "
        f"n_basis={N} RBF weights (too few samples or progress not covered); the rest are "
        f"{how}. If this is a cross-validation fold, the splitter cut the recording: pass "
        "groups= to a group splitter, e.g. cv=LeaveOneGroupOut() or GroupKFold() with "
        "groups=asm.model_selection.condition_groups(X) (or recording_groups(X)), or use "
        "asm.model_selection.LeaveOneConditionOut / HeldOutConditions",
        RBFEncodingWarning,
        stacklevel=3,
    )
