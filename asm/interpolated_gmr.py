"""Interpolated HMM-GMR sensory model (Girgin and Ugur, §II-E and §III-G).

One :class:`~asm.hmm_gmr.HMMGMRRegressor` is fitted per known task condition (each distinct
row of task parameters in the table; at least two). For a new condition the GMR *outputs* of
neighbouring conditions are combined by distance, as the paper does for the wrist angle
(models at 0.7 and 0.2 rad, prediction at 0.45 rad); the HMM states themselves are not
interpolated because they are not temporally aligned across models (§II-E).

Interpolation weights ``w_i`` for a query ``p``:

- **one task parameter**: linear interpolation between the two bracketing conditions,
  ``w = (1 - lam, lam)`` with ``lam = (p - c_lo) / (c_hi - c_lo)``;
- **several task parameters**: inverse-distance weighting ``w_i ∝ d_i^-power`` over the
  ``n_neighbors`` nearest conditions (default ``n_params + 1``), with distances measured after
  dividing each parameter by its range over the known conditions;
- **at a known condition** the weight of that condition is exactly 1 (predictions equal its
  sub-model's);
- **outside the known range** (1-D: beyond the smallest or largest condition; several
  parameters: outside the per-parameter bounding box) ``out_of_range="raise"`` raises a
  ``ValueError``, ``out_of_range="clamp"`` moves the query onto the range first (1-D: the
  nearest end condition is used as is). There is no extrapolation.

The mean is ``sum_i w_i E_i[y | s]``. The covariance is interpolated with the same weights,
``sum_i w_i Cov_i[y | s]`` (a convex combination, hence positive definite), and the standard
deviation is the square root of its diagonal, ``sqrt(sum_i w_i Var_i[y | s])``.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm._loaded_state import (
    nest_state,
    object_from_state,
    object_state,
    require_bounded,
    unnest_state,
)
from asm._profile_base import ProfileRegressorBase, check_task_params, restore_on_error
from asm.gmr import ScalarInputGMR
from asm.hmm_gmr import HMMGMRRegressor, check_hmm_hyperparameters, is_real

__all__ = ["InterpolatedGMRRegressor", "InterpolatedProfile"]

#: Accepted values of ``out_of_range`` (the same option name and ``"raise"`` value as the LWR
#: models, :data:`asm.kernels.OUT_OF_RANGE_MODES`; ``"clamp"`` is this model's fallback).
OUT_OF_RANGE_MODES = ("raise", "clamp")

#: Largest inverse-distance exponent accepted.
_MAX_POWER = 10.0


class InterpolatedProfile:
    """``p(s) = sum_i w_i p_i(s)`` for fixed interpolation weights (``s`` in ``[0, 1]``).

    Parameters
    ----------
    profiles : list of asm.gmr.ScalarInputGMR
        Profiles of the contributing conditions.
    weights : array-like of shape (len(profiles),)
        Non-negative weights summing to 1.

    Notes
    -----
    ``p(s)``: float -> (n_channels,), array (m,) -> (m, n_channels). ``p.std(s)``,
    ``p.cov(s)`` and ``p.mean_std(s)`` give the interpolated uncertainty (covariances
    combined with the same weights).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.gmr import ScalarInputGMR
    >>> from asm.interpolated_gmr import InterpolatedProfile
    >>> low = ScalarInputGMR([1.0], [[0.5, 0.0]], [np.eye(2)])
    >>> high = ScalarInputGMR([1.0], [[0.5, 10.0]], [np.eye(2)])
    >>> p = InterpolatedProfile([low, high], [0.75, 0.25])
    >>> print(np.round(p(0.5), 3))
    [2.5]
    """

    def __init__(self, profiles: list[ScalarInputGMR], weights: ArrayLike) -> None:
        self.profiles = list(profiles)
        self.weights = np.asarray(weights, dtype=np.float64)

    def __call__(self, s: float | ArrayLike) -> NDArray[np.float64]:
        """Interpolated conditional mean at progress ``s`` (``s`` checked by each profile)."""
        out = self.weights[0] * self.profiles[0](s)
        for w, p in zip(self.weights[1:], self.profiles[1:], strict=True):
            out = out + w * p(s)
        return out

    def mean_std(self, s: float | ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Interpolated mean and standard deviation ``sqrt(sum_i w_i Var_i)`` at ``s``."""
        mean = 0.0
        var = 0.0
        for w, p in zip(self.weights, self.profiles, strict=True):
            m, sd = p.mean_std(s)
            mean = mean + w * m
            var = var + w * sd**2
        return mean, np.sqrt(var)

    def std(self, s: float | ArrayLike) -> NDArray[np.float64]:
        """Interpolated standard deviation at ``s``."""
        return self.mean_std(s)[1]

    def cov(self, s: float | ArrayLike) -> NDArray[np.float64]:
        """Interpolated covariance ``sum_i w_i Cov_i`` at ``s``."""
        out = 0.0
        for w, p in zip(self.weights, self.profiles, strict=True):
            out = out + w * p.cov(s)
        return out


class InterpolatedGMRRegressor(ProfileRegressorBase):
    """One HMM-GMR per known task condition, interpolated by distance for new conditions.

    Girgin and Ugur, §II-E / §III-G. See the module docstring for the interpolation rule.

    Parameters
    ----------
    n_states, covariance_type, n_iter, tol, reg_covar, random_state
        Passed to every :class:`~asm.hmm_gmr.HMMGMRRegressor` sub-model.
    out_of_range : {"raise", "clamp"}, default="raise"
        What to do with task parameters outside the range of the known conditions. In
        ``cross_val_score(..., cv=LeaveOneGroupOut())`` the held-out end conditions lie
        outside the training range: with ``"raise"`` their score is NaN (with sklearn's
        warning), with ``"clamp"`` they are predicted by the nearest known condition.
    n_neighbors : int or None, default=None
        Several task parameters only: number of nearest conditions in the inverse-distance
        weighting (default ``min(n_conditions, n_params + 1)``).
    power : float, default=2.0
        Several task parameters only: exponent of the inverse-distance weights, in
        ``(0, 10]`` (larger exponents overflow ``d^-power`` for nearby conditions).

    Attributes
    ----------
    models_ : list of HMMGMRRegressor
        Sub-models, one per condition, in the order of ``conditions_``.
    conditions_ : ndarray of shape (n_conditions, n_params)
        Distinct task parameters seen in fit, sorted (lexicographically).
    param_scale_ : ndarray of shape (n_params,)
        Range of each parameter over the conditions (1 where it does not vary); distances
        for several parameters are measured in these units.
    n_features_in_, n_params_, n_outputs_, n_recordings_ : int
        Columns of ``X``, task parameters, channels and recordings seen in fit.
    feature_names_in_ : ndarray of str
        Column names of ``X`` (when it had them).

    Notes
    -----
    ``profile(params)`` returns, at a known condition, that sub-model's regression
    (:class:`asm.gmr.ScalarInputGMR`), otherwise an :class:`InterpolatedProfile`; both offer
    ``p(s)``, ``p.std``, ``p.cov`` and ``p.mean_std`` (``profile(params, return_std=True)``
    is ``p.mean_std``). ``predict(X, return_std=True)`` gives the interpolated standard
    deviation. The sub-models are fitted by :meth:`HMMGMRRegressor.fit` on the rows of their
    condition, with the recordings as sequences (``lengths=``).

    References
    ----------
    .. [1] H. Girgin and E. Ugur, "Towards generalizable associative skill
           memories", §II-E and §III-G.

    Examples
    --------
    >>> import numpy as np
    >>> from asm import InterpolatedGMRRegressor
    >>> from asm.synthetic import make_insertion_like_library
    >>> X, y, _ = make_insertion_like_library([0.06, 0.12], n_samples=60, random_state=0)
    >>> model = InterpolatedGMRRegressor(n_states=4, random_state=0).fit(X, y)
    >>> idx, w = model.interpolation_weights([0.08])
    >>> print(idx, np.round(w, 3), model.profile([0.08])(0.5).shape)
    [0 1] [0.667 0.333] (6,)
    """

    def __init__(
        self,
        n_states: int = 10,
        covariance_type: str = "full",
        n_iter: int = 100,
        tol: float = 1e-2,
        reg_covar: float = 1e-6,
        random_state: Any = None,
        out_of_range: str = "raise",
        n_neighbors: int | None = None,
        power: float = 2.0,
    ) -> None:
        self.n_states = n_states
        self.covariance_type = covariance_type
        self.n_iter = n_iter
        self.tol = tol
        self.reg_covar = reg_covar
        self.random_state = random_state
        self.out_of_range = out_of_range
        self.n_neighbors = n_neighbors
        self.power = power

    _min_features = 2

    def _sub_estimator(self) -> HMMGMRRegressor:
        params = HMMGMRRegressor().get_params(deep=False)
        return HMMGMRRegressor(**{k: getattr(self, k) for k in params})

    def _check_hyper(self) -> None:
        check_hmm_hyperparameters(self)
        if not isinstance(self.out_of_range, str) or self.out_of_range not in OUT_OF_RANGE_MODES:
            raise ValueError(
                f"out_of_range: expected one of {OUT_OF_RANGE_MODES}, got {self.out_of_range!r}"
            )
        k = self.n_neighbors
        if k is not None and (isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 1):
            raise ValueError(f"n_neighbors: expected None or an integer >= 1, got {k!r}")
        if not is_real(self.power) or not 0.0 < self.power <= _MAX_POWER:  # False for NaN
            raise ValueError(f"power: expected a number in (0, {_MAX_POWER:g}], got {self.power!r}")

    @restore_on_error
    def fit(self, X: ArrayLike, y: ArrayLike) -> InterpolatedGMRRegressor:
        """Fit one HMM-GMR per distinct row of task parameters.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_params + 1)
            Task parameters (at least one column), then progress ``s`` in ``[0, 1]``.
        y : array-like of shape (n_samples, n_channels) or (n_samples,)

        Returns
        -------
        self
        """
        self._check_hyper()
        X_arr, y_arr, bounds = self._validate_fit_table(X, y)
        params = X_arr[:, :-1]
        rec_params = np.array([params[a] for a, _ in bounds])
        conditions, rec_label = np.unique(rec_params, axis=0, return_inverse=True)
        rec_label = np.asarray(rec_label).ravel()
        if conditions.shape[0] < 2:
            raise ValueError(
                f"X: expected recordings at >= 2 distinct task conditions, got "
                f"{conditions.shape[0]}"
            )
        models = []
        for c in range(conditions.shape[0]):
            recs = [bounds[i] for i in np.flatnonzero(rec_label == c)]
            rows = np.concatenate([np.arange(a, b) for a, b in recs])
            lengths = np.array([b - a for a, b in recs])
            try:
                sub = self._sub_estimator().fit(X_arr[rows], y_arr[rows], lengths=lengths)
            except ValueError as exc:
                raise ValueError(f"at task parameters {conditions[c].tolist()}: {exc}") from exc
            models.append(sub)
        self._set_conditions(models, conditions)
        return self

    def _set_conditions(self, models: list[HMMGMRRegressor], conditions: NDArray) -> None:
        """Store the sub-models, their conditions and the parameter scale."""
        scale = np.ptp(conditions, axis=0)
        scale[scale <= 0] = 1.0
        self.models_ = models
        self.conditions_ = conditions
        self.param_scale_ = scale

    # ------------------------------------------------------------------ interpolation
    def interpolation_weights(self, params: ArrayLike) -> tuple[NDArray[np.int_], NDArray]:
        """Sub-models and weights used for the task parameters ``params``.

        Parameters
        ----------
        params : array-like of shape (n_params,)

        Returns
        -------
        index : ndarray of int
            Indices into ``models_``.
        weights : ndarray of float
            Non-negative weights summing to 1.
        """
        self._require_fitted()
        return self._weights(check_task_params(params, self.n_params_))

    def _weights(self, p: NDArray[np.float64]) -> tuple[NDArray[np.int_], NDArray]:
        C = self.conditions_
        lo, hi = C.min(axis=0), C.max(axis=0)
        if np.any(p < lo) or np.any(p > hi):
            if self.out_of_range == "raise":
                raise ValueError(
                    f"params: {p.tolist()} lies outside the known conditions (per parameter "
                    f"from {lo.tolist()} to {hi.tolist()}); pass out_of_range='clamp' to use the "
                    f"nearest end of the range"
                )
            p = np.clip(p, lo, hi)
        exact = np.flatnonzero(np.all(C == p, axis=1))
        if exact.size:
            return exact[:1], np.ones(1)
        if C.shape[1] == 1:
            c = C[:, 0]  # sorted by np.unique
            j = int(np.searchsorted(c, p[0]) - 1)
            lam = (p[0] - c[j]) / (c[j + 1] - c[j])
            return np.array([j, j + 1]), np.array([1.0 - lam, lam])
        d = np.linalg.norm((C - p) / self.param_scale_, axis=1)
        k = self.n_neighbors or C.shape[1] + 1
        k = min(int(k), C.shape[0])
        idx = np.argsort(d, kind="stable")[:k]
        w = d[idx] ** (-float(self.power))
        return idx, w / w.sum()

    def _groups(
        self, X_arr: NDArray[np.float64]
    ) -> Iterator[tuple[NDArray[np.int_], NDArray[np.int_], NDArray[np.float64]]]:
        """Yield ``(rows, sub-model indices, weights)`` per distinct row of task parameters."""
        uniq, inv = np.unique(X_arr[:, :-1], axis=0, return_inverse=True)
        inv = np.asarray(inv).ravel()
        for u in range(uniq.shape[0]):
            idx, w = self._weights(uniq[u])
            yield np.flatnonzero(inv == u), idx, w

    def _make_profile(self, h: NDArray[np.float64]) -> ScalarInputGMR | InterpolatedProfile:
        """At a known condition, that sub-model's profile; otherwise the weighted combination.

        Both offer ``p(s)``, ``p.std``, ``p.cov`` and ``p.mean_std``.
        """
        idx, w = self._weights(h)
        if idx.size == 1:
            return self.models_[int(idx[0])].gmr_
        return InterpolatedProfile([self.models_[int(i)].gmr_ for i in idx], w)

    def _make_spread(self, h: NDArray[np.float64]) -> Any:
        return self._make_profile(h).mean_std

    def predict_cov(self, X: ArrayLike) -> NDArray[np.float64]:
        """Interpolated conditional covariance ``(n_samples, n_channels, n_channels)``.

        ``sum_i w_i Cov_i[y | s]`` with the interpolation weights of each row's task
        parameters.
        """
        X_arr = self._validate_query_table(X)
        out = np.zeros((X_arr.shape[0], self.n_outputs_, self.n_outputs_))
        for rows, idx, w in self._groups(X_arr):
            for i, wi in zip(idx, w, strict=True):
                out[rows] += wi * self.models_[int(i)].gmr_.cov(X_arr[rows, -1])
        return out

    # ------------------------------------------------------------------ persistence
    def _get_state(self) -> tuple[dict[str, np.ndarray], dict]:
        arrays, meta = self._base_state()
        arrays["conditions"] = self.conditions_
        sub_meta = []
        for i, m in enumerate(self.models_):
            a, m_meta = object_state(m)
            arrays.update(nest_state(f"model{i}", a))
            sub_meta.append(m_meta)
        meta["models"] = sub_meta
        return arrays, meta

    @classmethod
    def _from_state(cls, arrays: dict[str, np.ndarray], meta: dict) -> InterpolatedGMRRegressor:
        """Rebuild a fitted model and its sub-models (files of the earlier format too)."""
        sub_meta = meta.get("models") if isinstance(meta, dict) else None
        if not isinstance(sub_meta, list):
            raise ValueError("path: field 'models' must be a list (one entry per condition)")
        models = [
            object_from_state(HMMGMRRegressor, unnest_state(f"model{i}", arrays), m)
            for i, m in enumerate(sub_meta)
        ]
        # the earlier format stored no count of recordings: the sub-models' sum
        est = cls._base_from_state(
            meta, defaults={"n_recordings_": sum(m.n_recordings_ for m in models)}
        )
        est._check_hyper()
        n_features_in = est.n_features_in_
        conditions = require_bounded(arrays, "conditions", ndim=2)
        if conditions.shape[0] != len(sub_meta) or conditions.shape[0] < 2:
            raise ValueError("path: InterpolatedGMRRegressor needs one model per condition")
        if conditions.shape[1] != n_features_in - 1:
            raise ValueError("path: InterpolatedGMRRegressor conditions have the wrong width")
        # fit stores the distinct conditions sorted (np.unique); the interpolation relies on it
        if not np.array_equal(np.unique(conditions, axis=0), conditions):
            raise ValueError(
                "path: array 'conditions' must hold distinct rows in sorted order, as fit "
                "stores them"
            )
        if any(m.n_outputs_ != est.n_outputs_ for m in models):
            raise ValueError("path: InterpolatedGMRRegressor sub-models disagree on channels")
        if any(m.n_features_in_ != n_features_in for m in models):
            raise ValueError(
                f"path: field 'n_features_in' of a sub-model differs from the model's "
                f"{n_features_in}"
            )
        est._set_conditions(models, conditions)
        return est
