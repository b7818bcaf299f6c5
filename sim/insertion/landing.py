"""The landing apart from the insertion, and the measures of K1 on one stated axis.

An insertion ends with the peg landing on the bottom of the hole: a force spike of tens of
newtons at the end of a bore where the forces are a few newtons. A mean over the whole
execution is then decided by the landing. Here an execution is split at the **landing**, the
first sample at which the tip is within :data:`LANDING_TOLERANCE_M` of the bottom
(``depth >= target_depth - LANDING_TOLERANCE_M``); the samples before it are the
**insertion**, those from it on the **landing**.

The force measures of K1 (Kramberger et al. 2016, Figs. 7, 9: the measured forces lie close
to the generalized profile, the nearest demonstration's far from it) are computed on one
axis, the samples of the *generalized* execution, each at its own phase ``s_i``:

- numerator ``RMS_i || F_measured(t_i) - F_generalized(s_i) ||``,
- denominator ``RMS_i || F_nearest(s_i) - F_generalized(s_i) ||``,

so phase stopping, which adds samples where the execution dwells, weights both halves alike.
The uniform-in-phase values (the same differences on an even grid of ``s``, the measured
force interpolated at each ``s``) are reported beside them as a detail.

All forces are the three force channels (N); durations in s.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "LANDING_TOLERANCE_M",
    "UNIFORM_GRID",
    "k1_terms",
    "landing_index",
    "split_measures",
]

#: The landing starts at the first sample whose tip is within this of the bottom (m)
LANDING_TOLERANCE_M = 1e-3
#: Points of the even phase grid of the uniform-in-phase detail
UNIFORM_GRID = 201


def landing_index(
    depth: ArrayLike, target_depth: float, tolerance: float = LANDING_TOLERANCE_M
) -> int | None:
    """Return the index of the first sample within ``tolerance`` of the bottom, or None.

    Parameters
    ----------
    depth : array-like of shape (T,)
        Insertion depth of the tip at each sample (m).
    target_depth : float
        Depth of the hole's bottom (m).
    tolerance : float, default=LANDING_TOLERANCE_M
        How close to the bottom counts as landed (m), positive.

    Returns
    -------
    int or None
        The first ``i`` with ``depth[i] >= target_depth - tolerance``; None if the tip never
        got that deep (or the target is not finite).

    Examples
    --------
    >>> landing_index([0.0, 0.05, 0.1195, 0.12, 0.12], 0.12)
    2
    >>> landing_index([0.0, 0.05, 0.1], 0.12) is None
    True
    """
    d = np.asarray(depth, dtype=np.float64).reshape(-1)
    if not (np.isfinite(target_depth) and tolerance > 0):
        return None
    hit = np.flatnonzero(d >= float(target_depth) - float(tolerance))
    return int(hit[0]) if hit.size else None


def _rms(diff: NDArray[np.float64]) -> float:
    if diff.shape[0] == 0:
        return float("nan")
    return float(np.sqrt(np.mean(np.sum(diff[:, :3] ** 2, axis=1))))


def _uniform_measured(s: NDArray, measured: NDArray, grid: NDArray) -> NDArray:
    """Return the measured force as a function of the phase on ``grid`` (mean over equal s)."""
    keys, inv = np.unique(s, return_inverse=True)
    mean = np.zeros((keys.size, 3))
    np.add.at(mean, inv, measured[:, :3])
    mean /= np.bincount(inv, minlength=keys.size)[:, None]
    if keys.size == 1:
        return np.repeat(mean, grid.size, axis=0)
    return np.column_stack([np.interp(grid, keys, mean[:, k]) for k in range(3)])


def k1_terms(
    progress: ArrayLike,
    measured: ArrayLike,
    generalized_profile: Callable[[NDArray], ArrayLike],
    nearest_profile: Callable[[NDArray], ArrayLike] | None,
) -> dict[str, float]:
    """Return the two halves of K1 on the samples of one (generalized) execution, and detail.

    Parameters
    ----------
    progress : array-like of shape (T,)
        The execution's phase ``s_i`` at each sample, in [0, 1].
    measured : array-like of shape (T, 3 or 6)
        The measured wrench (N, N m), tool frame.
    generalized_profile, nearest_profile : callable
        ``p(s) -> (len(s), 6)``: the generalized and the nearest demonstration's profiles
        at the execution's depth. Without ``nearest_profile`` the denominators are NaN.

    Returns
    -------
    dict
        ``k1_num_N`` (RMS measured - generalized), ``k1_den_N`` (RMS nearest - generalized)
        over the samples; ``k1_num_uniform_N``, ``k1_den_uniform_N`` on
        :data:`UNIFORM_GRID` even phases over the executed range of ``s``.

    Examples
    --------
    >>> import numpy as np
    >>> from sim.insertion.landing import k1_terms
    >>> s = np.linspace(0.0, 1.0, 101)
    >>> generalized = lambda s: np.outer(s, [0, 0, -10.0, 0, 0, 0])  # -10 N at the bottom
    >>> nearest = lambda s: np.outer(s, [0, 0, -12.0, 0, 0, 0])
    >>> measured = generalized(s) + [0, 0, -1.0, 0, 0, 0]  # 1 N more than expected throughout
    >>> terms = k1_terms(s, measured, generalized, nearest)
    >>> round(terms["k1_num_N"], 3), round(terms["k1_num_N"] / terms["k1_den_N"], 3)
    (1.0, 0.864)
    """
    s = np.asarray(progress, dtype=np.float64).reshape(-1)
    m = np.asarray(measured, dtype=np.float64)
    out = {"k1_num_N": float("nan"), "k1_den_N": float("nan")}
    out |= {"k1_num_uniform_N": float("nan"), "k1_den_uniform_N": float("nan")}
    if s.size == 0:
        return out
    gen = np.asarray(generalized_profile(s), dtype=np.float64)
    out["k1_num_N"] = _rms(m[:, :3] - gen[:, :3])
    grid = np.linspace(float(s.min()), float(s.max()), UNIFORM_GRID)
    gen_u = np.asarray(generalized_profile(grid), dtype=np.float64)
    out["k1_num_uniform_N"] = _rms(_uniform_measured(s, m, grid) - gen_u[:, :3])
    if nearest_profile is not None:
        near = np.asarray(nearest_profile(s), dtype=np.float64)
        out["k1_den_N"] = _rms(near[:, :3] - gen[:, :3])
        near_u = np.asarray(nearest_profile(grid), dtype=np.float64)
        out["k1_den_uniform_N"] = _rms(near_u[:, :3] - gen_u[:, :3])
    return out


def split_measures(
    res: Any,
    generalized_profile: Callable[[NDArray], ArrayLike],
    nearest_profile: Callable[[NDArray], ArrayLike] | None = None,
    tolerance: float = LANDING_TOLERANCE_M,
) -> dict[str, Any]:
    """K1's halves, the tracking RMSE and the time spent, whole and split at the landing.

    Parameters
    ----------
    res : sim.insertion.execution.ExecutionResult
        An execution (its ``t``, ``progress``, ``depth``, ``target_depth``, wrenches).
    generalized_profile, nearest_profile : callable
        As in :func:`k1_terms`.
    tolerance : float, default=LANDING_TOLERANCE_M
        Of :func:`landing_index` (m).

    Returns
    -------
    dict
        ``landing_t_s`` and ``landing_s`` (None if the tip never landed); for each part
        ``""`` (the whole execution), ``"_insertion"`` and ``"_landing"``:
        ``k1_num_N<part>``, ``k1_den_N<part>``, ``tracking_rmse_N<part>`` (measured vs the
        execution's own reference) and ``time_s<part>`` (time spent in the part); the
        uniform-in-phase detail of the whole execution.
    """
    n = int(np.asarray(res.t).size)
    i = landing_index(res.depth, res.target_depth, tolerance)
    t = np.asarray(res.t, dtype=np.float64)
    out: dict[str, Any] = {
        "landing_t_s": None if i is None else float(t[i]),
        "landing_s": None if i is None else float(res.progress[i]),
    }
    end = float(res.duration)
    parts = {"": slice(0, n), "_insertion": slice(0, n if i is None else i)}
    parts["_landing"] = slice(n if i is None else i, n)
    for suffix, sl in parts.items():
        terms = k1_terms(
            res.progress[sl], res.measured_wrench[sl], generalized_profile, nearest_profile
        )
        out[f"k1_num_N{suffix}"] = terms["k1_num_N"]
        out[f"k1_den_N{suffix}"] = terms["k1_den_N"]
        if suffix == "":
            out["k1_num_uniform_N"] = terms["k1_num_uniform_N"]
            out["k1_den_uniform_N"] = terms["k1_den_uniform_N"]
        out[f"tracking_rmse_N{suffix}"] = _rms(
            np.asarray(res.expected_wrench)[sl] - np.asarray(res.measured_wrench)[sl]
        )
    t_land = end if i is None else min(float(t[i]), end)
    out["time_s"] = end
    out["time_s_insertion"] = t_land
    out["time_s_landing"] = max(end - t_land, 0.0)
    return out
