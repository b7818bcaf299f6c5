"""Baseline sensory models without generalization over task parameters.

- :class:`NearestDemoRegressor`: the baseline of Kramberger et al. 2016 (§IV): the
  force/torque profile of the recording whose task parameters are nearest to the query,
  mapped onto the progress axis (piecewise-linear interpolation of its samples over ``s``).
- :class:`StoredProfileRegressor`: one stored profile, as in Pastor et al.'s original
  associative skill memories (IROS 2011): the mean of the recordings' profiles over progress,
  the same for every query (task parameters are ignored).

Both follow the table contract of :mod:`asm.table` and offer the fast ``profile(params)``
(the rule of every sensory model, :mod:`asm._profile_base`); neither has a spread
(``predict(X, return_std=True)`` says so).
"""

from __future__ import annotations

import bisect
import numbers
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.utils.validation import check_is_fitted

from asm._checks import check_radius
from asm._profile_base import (
    ProfileFn,
    ProfileRegressorBase,
    progress_array,
    progress_error,
    require_shape,
    restore_on_error,
)
from asm.kernels import check_scales, scaled_distance
from asm.persistence import require_array, require_nondecreasing

__all__ = [
    "N_GRID_MAX",
    "NearestDemoRegressor",
    "StoredProfileRegressor",
    "piecewise_linear_profile",
]

#: Largest progress grid of :class:`StoredProfileRegressor` (points).
N_GRID_MAX = 1_000_000


def piecewise_linear_profile(s_knots: NDArray[np.float64], y: NDArray[np.float64]) -> ProfileFn:
    """Fast piecewise-linear interpolant of samples over progress.

    Parameters
    ----------
    s_knots : ndarray of shape (T,)
        Non-decreasing progress values (repeated values allowed: the later sample wins).
    y : ndarray of shape (T, n_channels)
        Values at the knots.

    Returns
    -------
    callable
        ``p(s)``: scalar -> ``(n_channels,)``, array ``(m,)`` -> ``(m, n_channels)``; the end
        values are held outside ``[s_knots[0], s_knots[-1]]``. ``s`` outside ``[0, 1]``, NaN,
        inf or complex raises a ``ValueError`` naming ``s`` (see :mod:`asm._profile_base`).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.baselines import piecewise_linear_profile
    >>> p = piecewise_linear_profile(np.array([0.0, 1.0]), np.array([[0.0, 10.0], [2.0, 20.0]]))
    >>> print(p(0.25))
    [ 0.5 12.5]
    """
    s_knots = np.asarray(s_knots, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    if s_knots.shape[0] == 1:
        const = y[0].copy()

        def p_const(s: Any) -> NDArray[np.float64]:
            if isinstance(s, float | int):
                if not 0.0 <= s <= 1.0:  # False for NaN too
                    raise progress_error(s)
                return const.copy()
            s = progress_array(s)
            return np.broadcast_to(const, (*s.shape, const.shape[0])).copy()

        return p_const
    ds = np.diff(s_knots)
    dy = np.diff(y, axis=0)
    slope = np.zeros_like(dy)
    nz = ds > 0
    slope[nz] = dy[nz] / ds[nz, None]
    base = y[:-1]
    s0 = s_knots[:-1]
    knots = s_knots.tolist()
    lo, hi = knots[0], knots[-1]
    n_seg = ds.shape[0]
    last = y[-1].copy()
    bisect_right = bisect.bisect_right
    searchsorted = np.searchsorted
    clip = np.clip

    def p(s: Any) -> NDArray[np.float64]:
        if isinstance(s, float | int):
            if not 0.0 <= s <= 1.0:  # False for NaN too
                raise progress_error(s)
            if s < lo:
                s = lo
            if s >= hi:  # also a recording whose progress is one repeated value
                return last.copy()
            i = bisect_right(knots, s) - 1
            return base[i] + (s - knots[i]) * slope[i]
        s = clip(progress_array(s), lo, hi)
        i = clip(searchsorted(s_knots, s, side="right") - 1, 0, n_seg - 1)
        out = base[i] + (s - s0[i])[..., None] * slope[i]
        out[s >= hi] = last
        return out

    return p


class NearestDemoRegressor(ProfileRegressorBase):
    """The nearest recording's wrench profile (the baseline of Kramberger et al. 2016, §IV).

    Parameters
    ----------
    param_scale : None, float or array-like of shape (n_params,), default=None
        Divisor of each task parameter's offset in the distance (units of that parameter);
        ``None`` means 1 (plain Euclidean distance in the data's units).
    ties : {"first", "lower", "upper"}, default="first"
        Which recording a query equally near to several gets (e.g. 13 cm between the 12 and
        14 cm recordings): the first in table order, or the one with the lowest / highest
        task parameters (compared in column order). Distances within a relative ``1e-9`` of
        the nearest count as equal, so a query halfway between two supports is a tie
        whatever the rounding of its decimal value.

    Attributes
    ----------
    supports_ : ndarray of shape (n_recordings, n_params)
        Task parameters of the recordings.
    s_ : ndarray of shape (n_samples,)
        Progress of all samples, recordings concatenated.
    y_ : ndarray of shape (n_samples, n_channels)
        Channels of all samples.
    offsets_ : ndarray of shape (n_recordings + 1,)
        Row ranges of the recordings in ``s_`` / ``y_``.
    n_features_in_, n_params_, n_outputs_, n_recordings_ : int
        Columns of ``X``, task parameters, channels and recordings seen in fit.
    feature_names_in_ : ndarray of str
        Column names of ``X`` (when it had them).

    Notes
    -----
    ``profile(params)(s)`` accepts progress ``s`` in ``[0, 1]`` only (as ``predict`` does);
    NaN, inf, complex or values outside raise a ``ValueError`` naming ``s``.

    Between its samples a recording is interpolated linearly over ``s``; outside its first
    and last progress value its end values are held.

    References
    ----------
    .. [1] A. Kramberger, A. Gams, B. Nemec, C. Schou, D. Chrysostomou, O. Madsen and A. Ude,
           "Transfer of contact skills to new environmental conditions", IEEE-RAS Humanoids 2016,
           pp. 668-675, §IV (the nearest-demonstration baseline).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.baselines import NearestDemoRegressor, N_GRID_MAX
    >>> from asm.synthetic import make_insertion_like_library
    >>> X, y, depth = make_insertion_like_library(n_samples=50, random_state=0)
    >>> model = NearestDemoRegressor().fit(X, y)
    >>> print(model.n_recordings_, model.n_params_, model.n_outputs_)
    7 1 6
    >>> print(np.round(model.profile([0.09])(0.5)[2], 2))
    -9.5
    """

    _TIES = ("first", "lower", "upper")

    def __init__(self, param_scale: Any = None, ties: str = "first") -> None:
        self.param_scale = param_scale
        self.ties = ties

    def _scale(self, p: int) -> NDArray[np.float64]:
        if self.param_scale is None:
            return np.ones(p)
        return check_radius(check_scales(self.param_scale, p, "param_scale"), "param_scale")

    @restore_on_error
    def fit(self, X: ArrayLike, y: ArrayLike) -> NearestDemoRegressor:
        """Store the recordings.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_params + 1)
            Task parameters, then progress ``s`` last (see :mod:`asm.table`).
        y : array-like of shape (n_samples, n_channels) or (n_samples,)

        Returns
        -------
        self
        """
        if self.param_scale is not None:
            self._scale(np.shape(X)[1] - 1 if np.ndim(X) == 2 else 0)
        self._check_hyper(None)
        Xa, ya, bounds = self._validate_fit_table(X, y)
        self.scale_ = self._scale(self.n_params_)
        self.supports_ = np.array([Xa[a, :-1] for a, _ in bounds]).reshape(
            len(bounds), self.n_params_
        )
        self.s_ = Xa[:, -1].copy()
        self.y_ = ya.copy()
        self.offsets_ = np.array([a for a, _ in bounds] + [Xa.shape[0]], dtype=np.int64)
        return self

    def _check_hyper(self, n_params: int | None) -> None:
        """Check ``ties`` and, for a known number of task parameters, ``param_scale``."""
        if not isinstance(self.ties, str) or self.ties not in self._TIES:
            raise ValueError(f"ties: expected one of {self._TIES}, got {self.ties!r}")
        if n_params is not None:
            self._scale(n_params)

    def nearest(self, params: ArrayLike) -> int:
        """Index of the recording nearest to ``params`` (ties resolved by ``ties``)."""
        check_is_fitted(self)
        return self._nearest(self._check_query(params))

    def _nearest(self, h: NDArray[np.float64]) -> int:
        if self.n_params_ == 0:
            return 0
        d = scaled_distance(h, self.supports_, self.scale_)
        tied = np.flatnonzero(d <= d.min() * (1.0 + 1e-9))
        if tied.size == 1 or self.ties == "first":
            return int(tied[0])
        # lexicographic over the parameter columns, the first column deciding first
        order = np.lexsort(self.supports_[tied].T[::-1])
        return int(tied[order[0] if self.ties == "lower" else order[-1]])

    def _make_profile(self, h: NDArray[np.float64]) -> ProfileFn:
        i = self._nearest(h)
        a, b = int(self.offsets_[i]), int(self.offsets_[i + 1])
        return piecewise_linear_profile(self.s_[a:b], self.y_[a:b])

    def _get_state(self) -> tuple[dict[str, np.ndarray], dict]:
        arrays, meta = self._base_state()
        arrays.update(
            supports_=self.supports_,
            s_=self.s_,
            y_=self.y_,
            offsets_=self.offsets_,
            scale_=self.scale_,
        )
        return arrays, meta

    @classmethod
    def _from_state(cls, arrays: dict[str, np.ndarray], meta: dict) -> NearestDemoRegressor:
        est = cls._base_from_state(meta)
        est._check_hyper(est.n_params_)
        n_rec, p, C = est.n_recordings_, est.n_params_, est.n_outputs_
        est.supports_ = require_shape(arrays, "supports_", (n_rec, p))
        offsets = require_array(arrays, "offsets_", ndim=1)
        if (
            offsets.shape != (n_rec + 1,)
            or not np.issubdtype(offsets.dtype, np.integer)
            or offsets[0] != 0
            or np.any(np.diff(offsets) < 1)
        ):
            raise ValueError("path: offsets_ must be increasing integers starting at 0")
        n = int(offsets[-1])
        est.offsets_ = offsets.astype(np.int64)
        est.s_ = require_shape(arrays, "s_", (n,))
        est.y_ = require_shape(arrays, "y_", (n, C))
        est.scale_ = require_shape(arrays, "scale_", (p,))
        if np.any(est.s_ < 0) or np.any(est.s_ > 1):
            raise ValueError("path: s_ must lie in [0, 1]")
        require_nondecreasing(est.s_, "s_", segments=est.offsets_)
        # the distance divisors fit uses: param_scale checked by check_scales, or ones
        if not np.array_equal(est.scale_, est._scale(p)):
            raise ValueError(
                "path: array 'scale_' is not the distance scale fit computes from the "
                "param_scale hyper-parameter"
            )
        return est


class StoredProfileRegressor(ProfileRegressorBase):
    """One stored profile for every query (Pastor et al.'s associative skill memories).

    Each recording is interpolated linearly onto a common progress grid of ``n_grid``
    points (end values held outside its range) and the recordings are averaged. Task
    parameters are accepted (the table contract) but ignored.

    Parameters
    ----------
    n_grid : int, default=201
        Number of grid points over ``s`` in ``[0, 1]``, in ``[2, N_GRID_MAX]`` (10^6).

    Attributes
    ----------
    grid_ : ndarray of shape (n_grid,)
        Progress grid.
    profile_ : ndarray of shape (n_grid, n_channels)
        The stored (mean) profile on the grid.
    n_features_in_, n_params_, n_outputs_, n_recordings_ : int
        Columns of ``X``, task parameters, channels and recordings seen in fit.
    feature_names_in_ : ndarray of str
        Column names of ``X`` (when it had them).

    Notes
    -----
    ``profile(params)(s)`` accepts progress ``s`` in ``[0, 1]`` only (as ``predict`` does);
    NaN, inf, complex or values outside raise a ``ValueError`` naming ``s``.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.baselines import StoredProfileRegressor
    >>> from asm.synthetic import make_insertion_like_library
    >>> X, y, depth = make_insertion_like_library(n_samples=50, random_state=0)
    >>> model = StoredProfileRegressor(n_grid=101).fit(X, y)
    >>> print(np.round(model.profile([0.09])(1.0)[2], 2), N_GRID_MAX)
    -17.0 1000000
    """

    def __init__(self, n_grid: int = 201) -> None:
        self.n_grid = n_grid

    @restore_on_error
    def fit(self, X: ArrayLike, y: ArrayLike) -> StoredProfileRegressor:
        """Average the recordings' profiles over progress.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_params + 1)
            Task parameters (ignored), then progress ``s`` last.
        y : array-like of shape (n_samples, n_channels) or (n_samples,)

        Returns
        -------
        self
        """
        self._check_hyper()
        Xa, ya, bounds = self._validate_fit_table(X, y)
        grid = np.linspace(0.0, 1.0, int(self.n_grid))
        acc = np.zeros((grid.shape[0], ya.shape[1]))
        for a, b in bounds:
            acc += piecewise_linear_profile(Xa[a:b, -1], ya[a:b])(grid)
        self.grid_ = grid
        self.profile_ = acc / len(bounds)
        return self

    def _check_hyper(self) -> None:
        if (
            not isinstance(self.n_grid, numbers.Integral)
            or isinstance(self.n_grid, bool)
            or not 2 <= self.n_grid <= N_GRID_MAX
        ):
            raise ValueError(
                f"n_grid: expected an integer in [2, {N_GRID_MAX}], got {self.n_grid!r}"
            )

    def _make_profile(self, h: NDArray[np.float64]) -> ProfileFn:
        return piecewise_linear_profile(self.grid_, self.profile_)

    def _get_state(self) -> tuple[dict[str, np.ndarray], dict]:
        arrays, meta = self._base_state()
        arrays["profile_"] = self.profile_
        return arrays, meta

    @classmethod
    def _from_state(cls, arrays: dict[str, np.ndarray], meta: dict) -> StoredProfileRegressor:
        est = cls._base_from_state(meta)
        est._check_hyper()
        est.profile_ = require_shape(arrays, "profile_", (est.n_grid, est.n_outputs_))
        est.grid_ = np.linspace(0.0, 1.0, est.n_grid)
        return est
