r"""Locally weighted regression over task parameters: the tricube kernel and its weights.

Kramberger et al. 2016 generalize both the DMP parameters (eq. 6, after Ude et al.
2010) and the force/torque RBF weights (eqs. 7 and 12) to a new query ``h`` by locally
weighted regression (LWR) with the tricube kernel of eq. 13,

.. math:: K(d) = (1 - |d|^3)^3 \quad \text{if } |d| < 1, \quad 0 \text{ otherwise},

where ``d`` is the distance of the query to a stored example divided by the bandwidth. With
several task parameters the distance is the Euclidean norm of the per-parameter offsets, each
divided by its own bandwidth (a *scaled distance*), so parameters in different units (metres,
radians) can be mixed.

Because the local model is linear in the stored outputs, the LWR prediction at a query is a
fixed linear combination ``sum_i l_i y_i`` of the stored outputs ``y_i`` (the *equivalent
kernel*). :func:`lwr_weights` returns these ``l_i``; the callers apply them to whatever they
store (RBF weight matrices, DMP parameter vectors), which makes one query cost a few
microseconds.

Examples
--------
>>> from asm.kernels import MAX_SCALE, OUT_OF_RANGE_MODES
>>> print(MAX_SCALE, OUT_OF_RANGE_MODES)
1000000.0 ('raise', 'nearest')
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "MAX_SCALE",
    "OUT_OF_RANGE_MODES",
    "auto_bandwidth",
    "check_scales",
    "lwr_weights",
    "lwr_weights_1d",
    "resolve_bandwidth",
    "scaled_distance",
    "tricube",
]

#: Accepted values of the ``out_of_range`` option of the LWR models.
OUT_OF_RANGE_MODES = ("raise", "nearest")

#: Largest bandwidth or distance scale accepted, in the units of the task parameter. Beyond
#: it the tricube weight of every stored example of a library whose parameters span less
#: than ``1e3`` units is ``1.0`` in float64 (``3 (1e3 / 1e6)^3 < 2^-53`` is lost): the kernel
#: no longer localises anything, which is never what a given bandwidth means.
MAX_SCALE = 1e6

# Smallest admissible variance of the scaled offsets (dimensionless, offsets lie in (-1, 1))
# below which a direction counts as unsupported and the local model is constant along it.
_RANK_TOL = 1e-10


def tricube(d: ArrayLike) -> NDArray[np.float64]:
    """Tricube kernel of Kramberger et al. 2016, eq. 13.

    Parameters
    ----------
    d : array-like
        Distances already divided by the bandwidth (dimensionless). The sign is ignored.

    Returns
    -------
    ndarray
        ``(1 - |d|^3)^3`` where ``|d| < 1`` and exactly ``0`` elsewhere, same shape as ``d``.
        Finite support, continuous first and second derivatives.

    References
    ----------
    .. [1] A. Kramberger, A. Gams, B. Nemec, C. Schou, D. Chrysostomou, O. Madsen and A. Ude,
           "Transfer of contact skills to new environmental conditions", IEEE-RAS Humanoids 2016,
           pp. 668-675, §III-B, eq. 13 (the tricube kernel).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.kernels import tricube
    >>> print(np.round(tricube([0.0, 0.5, 1.0, 2.0]), 3))
    [1.   0.67 0.   0.  ]
    """
    a = np.minimum(np.abs(np.asarray(d, dtype=np.float64)), 1.0)  # (no overflow in a^3)
    u = 1.0 - a * a * a
    return u * u * u


def scaled_distance(query: ArrayLike, supports: ArrayLike, scale: ArrayLike) -> NDArray[np.float64]:
    """Euclidean distance of a query to stored task parameters, per-parameter scaled.

    Parameters
    ----------
    query : array-like of shape (n_params,)
        Task parameters of the query (e.g. a hole depth in metres).
    supports : array-like of shape (n_supports, n_params)
        Task parameters of the stored examples.
    scale : float or array-like of shape (n_params,)
        Positive divisor of each parameter's offset (in that parameter's units); ``inf``
        makes a parameter irrelevant.

    Returns
    -------
    ndarray of shape (n_supports,)
        ``sqrt(sum_j ((query_j - supports_ij) / scale_j)^2)``; zeros when ``n_params == 0``.

    Raises
    ------
    ValueError
        If shapes disagree or ``scale`` is not positive.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.kernels import scaled_distance
    >>> np.round(scaled_distance([0.1], [[0.04], [0.12]], [0.02]), 6)
    array([3., 1.])
    """
    q = np.asarray(query, dtype=np.float64).reshape(-1)
    S = np.asarray(supports, dtype=np.float64)
    if S.ndim != 2:
        raise ValueError(f"supports: expected a 2-D array (n_supports, n_params), got {S.shape}")
    if q.shape[0] != S.shape[1]:
        raise ValueError(f"query: expected {S.shape[1]} task parameter(s), got {q.shape[0]}")
    sc = np.broadcast_to(np.asarray(scale, dtype=np.float64), (S.shape[1],))
    if np.any(~(sc > 0)):
        raise ValueError(f"scale: expected positive values, got {sc}")
    if S.shape[1] == 0:
        return np.zeros(S.shape[0])
    D = (S - q) / sc
    return np.sqrt(np.einsum("ij,ij->i", D, D))


def auto_bandwidth(supports: NDArray[np.float64], factor: float = 1.5) -> NDArray[np.float64]:
    """Default bandwidth per task parameter: ``factor`` times the widest gap between supports.

    With ``factor > 1`` every query inside the range of the stored parameters has both of
    its bracketing neighbours (along each parameter) inside the kernel's support, which the
    locally linear model needs.

    Parameters
    ----------
    supports : ndarray of shape (n_supports, n_params)
        Stored task parameters.
    factor : float, default=1.5
        Multiple of the widest gap between neighbouring distinct values.

    Returns
    -------
    ndarray of shape (n_params,)
        Bandwidth in the units of each parameter; ``inf`` for a parameter with a single
        distinct value (the kernel then ignores it).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.kernels import auto_bandwidth
    >>> auto_bandwidth(np.array([[0.04], [0.08], [0.16]]))
    array([0.12])
    """
    out = np.empty(supports.shape[1])
    for j in range(supports.shape[1]):
        u = np.unique(supports[:, j])
        out[j] = factor * float(np.max(np.diff(u))) if u.size > 1 else np.inf
    return out


def check_scales(value: Any, n_params: int, name: str) -> NDArray[np.float64]:
    """Check a per-parameter length scale (a kernel bandwidth or a distance divisor).

    Parameters
    ----------
    value : float or array-like of shape (n_params,)
        One scale for every task parameter, or one per parameter (units of that parameter).
    n_params : int
        Number of task parameters.
    name : str
        The hyper-parameter's name, for the error message.

    Returns
    -------
    ndarray of shape (n_params,)
        The scales as float64.

    Raises
    ------
    ValueError
        Unless every scale is a real number in ``(0, MAX_SCALE]`` (NaN, inf, 0, negative,
        complex, strings and wrong lengths are refused); the message names ``name``.

    Examples
    --------
    >>> from asm.kernels import check_scales
    >>> check_scales(0.05, 2, "bandwidth")
    array([0.05, 0.05])
    >>> check_scales(-1.0, 1, "bandwidth")
    Traceback (most recent call last):
        ...
    ValueError: bandwidth: expected a positive number or 1 ...
    """
    expected = (
        f"{name}: expected a positive number or {n_params} positive numbers (one per task "
        f"parameter), each in (0, {MAX_SCALE:g}] in that parameter's units"
    )
    try:
        b = np.asarray(value)
        ok = b.dtype.kind in "iuf" and b.ndim <= 1 and (b.ndim == 0 or b.shape[0] == n_params)
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ValueError(f"{expected}, got {value!r}")
    b = b.astype(np.float64)
    if not np.all((b > 0.0) & (b <= MAX_SCALE)):  # False for NaN
        raise ValueError(f"{expected}, got {value!r}")
    return np.broadcast_to(b, (n_params,)).astype(np.float64)


def resolve_bandwidth(bandwidth: Any, supports: NDArray[np.float64]) -> NDArray[np.float64]:
    """Resolve a ``bandwidth`` hyper-parameter to the kernel radius per task parameter.

    Parameters
    ----------
    bandwidth : "auto", float or array-like of shape (n_params,)
        ``"auto"`` (:func:`auto_bandwidth`) or scales checked by :func:`check_scales`.
    supports : ndarray of shape (n_supports, n_params)
        Stored task parameters.

    Returns
    -------
    ndarray of shape (n_params,)

    Raises
    ------
    ValueError
        For any other string, or scales refused by :func:`check_scales`.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.kernels import resolve_bandwidth
    >>> supports = np.array([[0.04], [0.08], [0.16]])
    >>> print(resolve_bandwidth("auto", supports), resolve_bandwidth(0.05, supports))
    [0.12] [0.05]
    """
    if isinstance(bandwidth, str):
        if bandwidth != "auto":
            raise ValueError(f"bandwidth: expected 'auto' or positive numbers, got {bandwidth!r}")
        return auto_bandwidth(supports)
    return check_scales(bandwidth, supports.shape[1], "bandwidth")


def lwr_weights(
    query: NDArray[np.float64],
    supports: NDArray[np.float64],
    bandwidth: NDArray[np.float64],
    *,
    degree: int = 1,
    out_of_range: str = "raise",
) -> NDArray[np.float64]:
    r"""Equivalent-kernel weights of tricube locally weighted regression at one query.

    The local model is fitted by kernel-weighted least squares over the stored examples,

    .. math:: \min_{a, B} \sum_i K(d_i) \| a + B (h_i - h) - y_i \|^2,
              \quad d_i = \|(h_i - h) / b\|,

    (``degree=1``: locally linear, as Ude et al. 2010 and Kramberger et al. 2016, eq. 6;
    ``degree=0``: locally constant, ``B = 0``) and its value ``a`` at the query is
    ``sum_i l_i y_i``. This function returns ``l``. Directions of the parameter space in
    which the active examples do not vary (e.g. one active example, or several at the same
    parameters) get a zero slope, so the model is constant along them (minimum-norm
    solution, no ``LinAlgError``).

    Parameters
    ----------
    query : ndarray of shape (n_params,)
        Task parameters of the query.
    supports : ndarray of shape (n_supports, n_params)
        Task parameters of the stored examples.
    bandwidth : ndarray of shape (n_params,)
        Kernel radius per parameter, in that parameter's units (``inf``: ignored).
    degree : {0, 1}, default=1
        Degree of the local polynomial.
    out_of_range : {"raise", "nearest"}, default="raise"
        What to do when every kernel weight is zero (the query is farther than one bandwidth
        from all examples): raise a ``ValueError``, or return the nearest example (weights
        split equally among examples at the same smallest distance).

    Returns
    -------
    ndarray of shape (n_supports,)
        Weights summing to 1 (they may be negative for ``degree=1``: extrapolation).

    Raises
    ------
    ValueError
        If all kernel weights vanish and ``out_of_range="raise"``.

    References
    ----------
    .. [1] A. Kramberger, A. Gams, B. Nemec, C. Schou, D. Chrysostomou, O. Madsen and A. Ude,
           "Transfer of contact skills to new environmental conditions", IEEE-RAS Humanoids 2016,
           pp. 668-675, §III-B, eqs. 6 and 12 (locally weighted regression).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.kernels import lwr_weights
    >>> supports = np.array([[0.04], [0.08], [0.12], [0.16]])
    >>> w = lwr_weights(np.array([0.1]), supports, np.array([0.1]))
    >>> print(np.round(w, 3), round(w.sum(), 6))
    [0.165 0.335 0.335 0.165] 1.0
    """
    n_params = supports.shape[1]
    if n_params == 0:
        n = supports.shape[0]
        return np.full(n, 1.0 / n)
    D = (supports - query) / bandwidth  # scaled offsets, (n, p)
    if n_params == 1:
        D1 = D[:, 0]
        a = np.abs(D1)
    else:
        a = np.sqrt(np.einsum("ij,ij->i", D, D))
    c = np.minimum(a, 1.0)  # beyond the support; also keeps c^3 from overflowing
    u = 1.0 - c * c * c
    K = u * u * u
    total = K.sum()
    if not total > 0.0:
        return _out_of_range(a, query, supports, bandwidth, out_of_range)
    w = K / total
    if degree == 0:
        return w
    if n_params == 1:
        dbar = float(w @ D1)
        Dc = D1 - dbar
        S = float(w @ (Dc * Dc))
        if S <= _RANK_TOL:
            return w
        return w * (1.0 - Dc * (dbar / S))
    dbar = w @ D
    Dc = D - dbar
    S = (Dc * w[:, None]).T @ Dc
    evals, evecs = np.linalg.eigh(S)
    keep = evals > _RANK_TOL
    if not np.any(keep):
        return w
    coef = evecs[:, keep] @ ((evecs[:, keep].T @ dbar) / evals[keep])
    return w * (1.0 - Dc @ coef)


def lwr_weights_1d(
    query: float,
    supports: list[float],
    inv_bandwidth: float,
    degree: int = 1,
    out_of_range: str = "raise",
) -> list[float]:
    """:func:`lwr_weights` for one task parameter, in plain Python (fast for few supports).

    Gives the same weights as :func:`lwr_weights` (same rules, same rank tolerance); with
    the handful of recordings of a skill library (the paper has 7) a loop over Python floats
    is several times faster than numpy's per-call overhead.

    Parameters
    ----------
    query : float
        The task parameter of the query.
    supports : list of float
        Task parameter of each stored example.
    inv_bandwidth : float
        ``1 / bandwidth`` (``0`` for an infinite bandwidth).
    degree : {0, 1}, default=1
    out_of_range : {"raise", "nearest"}, default="raise"

    Returns
    -------
    list of float
        The weights ``l_i``.

    Examples
    --------
    >>> from asm.kernels import lwr_weights_1d
    >>> w = lwr_weights_1d(0.1, [0.04, 0.08, 0.12, 0.16], 1 / 0.1)
    >>> print([round(v, 3) for v in w])
    [0.165, 0.335, 0.335, 0.165]
    """
    D = [(h - query) * inv_bandwidth for h in supports]
    K = []
    for d in D:
        a = d if d >= 0.0 else -d
        if a < 1.0:
            u = 1.0 - a * a * a
            K.append(u * u * u)
        else:
            K.append(0.0)
    total = sum(K)
    if not total > 0.0:
        S = np.asarray(supports, dtype=np.float64)[:, None]
        bw = np.array([1.0 / inv_bandwidth if inv_bandwidth > 0 else np.inf])
        return _out_of_range(np.abs(np.asarray(D)), np.array([query]), S, bw, out_of_range).tolist()
    w = [k / total for k in K]
    if degree == 0:
        return w
    dbar = sum([wi * di for wi, di in zip(w, D, strict=True)])
    Dc = [di - dbar for di in D]
    S2 = sum([wi * dc * dc for wi, dc in zip(w, Dc, strict=True)])
    if S2 <= _RANK_TOL:
        return w
    r = dbar / S2
    return [wi * (1.0 - dc * r) for wi, dc in zip(w, Dc, strict=True)]


def _out_of_range(
    dist: NDArray[np.float64],
    query: NDArray[np.float64],
    supports: NDArray[np.float64],
    bandwidth: NDArray[np.float64],
    mode: str,
) -> NDArray[np.float64]:
    if mode == "nearest":
        nearest = dist <= dist.min() * (1.0 + 1e-12)
        return nearest / nearest.sum()
    i = int(np.argmin(dist))
    raise ValueError(
        f"params: the query {np.asarray(query).tolist()} is outside the kernel support of every "
        f"stored example (nearest {supports[i].tolist()} lies {dist[i]:.4g} bandwidths away, "
        f"bandwidth {np.asarray(bandwidth).tolist()}); widen bandwidth or set "
        f"out_of_range='nearest'"
    )
