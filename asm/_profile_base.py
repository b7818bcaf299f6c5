"""The one estimator base of the sensory models (LWR-RBF, HMM-GMR, interpolated GMR, baselines).

Not public. :class:`ProfileRegressorBase` gives the five sensory models of :mod:`asm`
(:class:`~asm.lwr_rbf.LWRRBFRegressor`, :class:`~asm.hmm_gmr.HMMGMRRegressor`,
:class:`~asm.interpolated_gmr.InterpolatedGMRRegressor`,
:class:`~asm.baselines.NearestDemoRegressor`, :class:`~asm.baselines.StoredProfileRegressor`)
and :class:`~asm.registration.RegisteredRegressor` (a base model on registered progress)
the same:

- **validation** of the estimator table (:mod:`asm.table`): each argument checked alone
  (errors name ``X`` or ``y``), then scikit-learn's ``validate_data`` (``n_features_in_``,
  ``feature_names_in_``), then the table contract and the magnitude bound;
- **fitted attributes** ``n_features_in_``, ``feature_names_in_`` (when ``X`` had column
  names), ``n_params_`` (task parameters: ``n_features_in_ - 1``), ``n_outputs_`` (channels)
  and ``n_recordings_``;
- **task-parameter check** (:func:`check_task_params`, also used by
  :class:`asm.generalization.MovementGeneralizer`);
- **``profile(params=None, *, return_std=False)``**, one rule for every model: ``params`` is
  the sequence of the ``n_params_`` task parameters seen in fit (e.g. ``[depth]`` in metres);
  ``None`` or an empty sequence means "no task parameters" and is accepted only by a model
  fitted without any (``n_params_ == 0``). A model whose prediction does not depend on the
  task parameters (HMM-GMR, the stored profile) still checks their number, so a call that
  would be wrong for another model is wrong for every model;
- **``predict(X, return_std=False)``**: one profile per distinct row of task parameters;
  ``return_std=True`` for the models with a spread (LWR-RBF, the GMR models);
- **state format** of :mod:`asm.persistence` (:meth:`ProfileRegressorBase._base_state`):
  ``{"params": hyper-parameters, "n_features_in_", "y_ndim_", "n_outputs_",
  "n_recordings_", "feature_names_in_"}`` plus each model's arrays; files of the earlier
  formats (``n_channels_``; HMM-GMR's ``n_features_in``, ``y_1d``...) still load;
- the check that a training table's recordings were not cut by a splitter that ignores
  groups (:func:`asm._splitters.warn_cut_recordings`).

The progress contract of ``profile(params)(s)``, shared by every sensory model: ``s`` must
be real and lie in ``[0, 1]``, the same values ``predict`` accepts in the last column of
``X``. NaN, inf, a value outside ``[0, 1]`` or a complex ``s`` raises a ``ValueError``
naming ``s``; nothing is clamped or extrapolated. (A DMP's ``progress`` is clipped at 1
after the nominal end, so a control loop that reads it never leaves the range.) The check
costs one chained comparison for a scalar (``0.0 <= s <= 1.0`` is False for NaN) and a
``min``/``max`` for an array.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np
import scipy.sparse
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator, MultiOutputMixin, RegressorMixin
from sklearn.exceptions import NotFittedError
from sklearn.utils.validation import check_array, validate_data

from asm._checks import check_magnitude
from asm._loaded_state import estimator_from_meta, json_params, require_bounded, require_int
from asm._splitters import warn_cut_recordings
from asm.table import check_progress, check_table, recording_bounds

ProfileFn = Callable[[Any], NDArray[np.float64]]
_F = TypeVar("_F", bound=Callable[..., Any])

#: Hint added to the error of a table whose progress column left ``[0, 1]``, the usual
#: cause being a scaler applied to every column in a ``Pipeline``.
SCALER_HINT = (
    "; a scaler in a Pipeline must leave the last column (progress s) alone, e.g. "
    "ColumnTransformer([('scale', StandardScaler(), slice(0, -1))], remainder='passthrough') "
    "(see docs/migration.md)"
)

#: Keys of the earlier state formats -> the key of the one format.
_LEGACY_KEYS = {
    "n_channels_": "n_outputs_",  # the profile regressors before 2026-12-25
    "n_features_in": "n_features_in_",  # HMM-GMR and interpolated GMR before 2026-12-25
    "n_recordings": "n_recordings_",
    "n_outputs": "n_outputs_",
}


class ProfileRegressorBase(MultiOutputMixin, RegressorMixin, BaseEstimator):
    """Base of the table regressors that answer a query with a profile over progress ``s``.

    Subclasses implement ``_check_hyper()`` (hyper-parameters), ``fit`` (calling
    :meth:`_validate_fit_table` first), ``_make_profile(h)`` and, for a spread,
    ``_make_spread(h)``; ``_get_state`` / ``_from_state`` build on :meth:`_base_state` and
    :meth:`_base_from_state`.
    """

    #: Smallest number of columns of ``X`` (task parameters + progress) the model needs.
    _min_features = 1
    #: Whether the prediction depends on the task parameters (HMM-GMR: no).
    _uses_params = True

    def __sklearn_is_fitted__(self) -> bool:
        # cheap answer for check_is_fitted (the default scans every attribute)
        return hasattr(self, "n_recordings_")

    def _require_fitted(self) -> None:
        """``check_is_fitted`` for the query path (same error, a fraction of the cost)."""
        if not hasattr(self, "n_recordings_"):
            raise NotFittedError(
                f"This {type(self).__name__} instance is not fitted yet. Call 'fit' with "
                f"appropriate arguments before using this estimator."
            )

    # ------------------------------------------------------------------ fitting helpers
    def _validate_fit_table(
        self, X: ArrayLike, y: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], list[tuple[int, int]]]:
        """Validate a training table and set the fitted bookkeeping.

        Returns
        -------
        X : ndarray of shape (n_samples, n_params + 1)
        y : ndarray of shape (n_samples, n_outputs)
        bounds : list of (int, int)
            Half-open row ranges of the recordings (:func:`asm.table.recording_bounds`).
        """
        if y is None:
            raise ValueError(
                f"y: {type(self).__name__} requires y to be passed, but the target y is None"
            )
        check_named(X, "X")
        check_named(y, "y")
        if len(X) != len(y):
            raise ValueError(f"y: expected {len(X)} rows to match X, got {len(y)}")
        # scikit-learn's checks and bookkeeping first (n_features_in_, feature names, its
        # standard messages for NaN/inf, complex, empty input), then the table contract
        Xv, yv = validate_data(
            self,
            X,
            y,
            reset=True,
            multi_output=True,
            y_numeric=True,
            dtype=np.float64,
            ensure_min_features=self._min_features,
        )
        if Xv.shape[0] < 2:
            raise ValueError(
                f"X: a recording needs at least 2 samples over progress s, got "
                f"n_samples={Xv.shape[0]}"
            )
        Xa, ya = _check_table(Xv, yv, min_features=self._min_features)
        check_magnitude(Xa, "X")
        check_magnitude(ya, "y")
        bounds = recording_bounds(Xa)
        warn_cut_recordings(Xa, bounds)
        self.y_ndim_ = 1 if np.ndim(yv) == 1 else 2
        self.n_params_ = Xa.shape[1] - 1
        self.n_outputs_ = ya.shape[1]
        self.n_recordings_ = len(bounds)
        return Xa, ya, bounds

    def _validate_query_table(self, X: ArrayLike) -> NDArray[np.float64]:
        """Validate a query table against what fit saw; return it as float64."""
        self._require_fitted()
        check_named(X, "X")
        Xv = validate_data(self, X, reset=False, dtype=np.float64)
        Xa, _ = _check_table(Xv, n_features=self.n_features_in_, min_features=self._min_features)
        check_magnitude(Xa, "X")
        return Xa

    def _shape_out(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return a 2-D result shaped as ``y`` was in fit (1-D ``y``: one column)."""
        return a[:, 0] if self.y_ndim_ == 1 else a

    # ------------------------------------------------------------------ prediction
    def predict(
        self, X: ArrayLike, return_std: bool = False
    ) -> NDArray[np.float64] | tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Predict the expected channels at the rows of a table.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_params + 1)
            Task parameters, then progress ``s`` in ``[0, 1]`` last.
        return_std : bool, default=False
            Also return the standard deviation of every channel (the units of ``y``): the
            model's spread (see the class's Notes). A model without one raises.

        Returns
        -------
        y_mean : ndarray of shape (n_samples, n_outputs), or (n_samples,) when fit on 1-D y
            Expected sensor values (the units of ``y``).
        y_std : ndarray of the same shape
            Only when ``return_std`` is true.
        """
        if not isinstance(return_std, bool | np.bool_):
            raise ValueError(f"return_std: expected True or False, got {return_std!r}")
        Xa = self._validate_query_table(X)
        make = self._make_spread if return_std else self._make_profile
        n = Xa.shape[0]
        mean = np.empty((n, self.n_outputs_))
        std = np.empty((n, self.n_outputs_)) if return_std else None
        s = Xa[:, -1]
        if self.n_params_ == 0 or not self._uses_params:
            groups = [(np.zeros(self.n_params_), slice(None))]
        else:
            uniq, inverse = np.unique(Xa[:, :-1], axis=0, return_inverse=True)
            inverse = inverse.reshape(-1)
            groups = [(uniq[k], np.flatnonzero(inverse == k)) for k in range(uniq.shape[0])]
        for h, rows in groups:
            out = make(h)(s[rows])
            if return_std:
                mean[rows], std[rows] = out
            else:
                mean[rows] = out
        if return_std:
            return self._shape_out(mean), self._shape_out(std)
        return self._shape_out(mean)

    def profile(self, params: ArrayLike | None = None, *, return_std: bool = False) -> ProfileFn:
        """Fast callable ``p(s)`` for fixed task parameters (for the control loop).

        Parameters
        ----------
        params : array-like of shape (n_params_,) or None, default=None
            Task parameters (e.g. ``[depth]`` in metres), as many as seen in fit. ``None``
            (or an empty sequence) for a model fitted without task parameters.
        return_std : bool, default=False
            Return a callable ``(mean, std)`` of ``s`` instead (the model's spread; a model
            without one raises).

        Returns
        -------
        callable
            ``p(s)``: for a scalar ``s`` an array of shape ``(n_outputs,)``, for an array of
            shape ``(m,)`` one of shape ``(m, n_outputs)``. ``s`` is progress in ``[0, 1]``;
            NaN, inf, complex or values outside ``[0, 1]`` raise a ``ValueError`` naming
            ``s`` (one comparison per scalar call; see the module docstring).

        Raises
        ------
        ValueError
            If ``params`` has the wrong length or is not finite (the same rule for every
            sensory model, :func:`check_task_params`).
        sklearn.exceptions.NotFittedError
            Before ``fit``.
        """
        self._require_fitted()
        h = self._check_query(params)
        return self._make_spread(h) if return_std else self._make_profile(h)

    def _check_query(self, params: ArrayLike | None) -> NDArray[np.float64]:
        return check_task_params(params, self.n_params_)

    def _make_profile(self, h: NDArray[np.float64]) -> ProfileFn:  # pragma: no cover
        raise NotImplementedError

    def _make_spread(self, h: NDArray[np.float64]) -> Callable[[Any], tuple[NDArray, NDArray]]:
        raise ValueError(
            f"return_std: {type(self).__name__} has no model of its spread; use "
            f"LWRRBFRegressor, HMMGMRRegressor or InterpolatedGMRRegressor"
        )

    # ------------------------------------------------------------------ persistence
    def _base_state(self) -> tuple[dict[str, np.ndarray], dict]:
        """Return the common part of the state: hyper-parameters and fitted bookkeeping."""
        self._require_fitted()
        meta = {
            "params": json_params(self),
            "n_features_in_": int(self.n_features_in_),
            "y_ndim_": int(self.y_ndim_),
            "n_outputs_": int(self.n_outputs_),
            "n_recordings_": int(self.n_recordings_),
        }
        if hasattr(self, "feature_names_in_"):
            meta["feature_names_in_"] = [str(n) for n in self.feature_names_in_]
        return {}, meta

    @classmethod
    def _base_from_state(cls, meta: dict, *, defaults: dict | None = None) -> Any:
        """Rebuild an estimator's hyper-parameters and bookkeeping from saved metadata.

        ``defaults`` fill fields that the earlier formats did not store (e.g. HMM-GMR's
        number of channels, implied by its arrays).
        """
        est = estimator_from_meta(cls, meta)
        meta = _current_keys(meta)
        for key, value in (defaults or {}).items():
            meta.setdefault(key, value)
        for key in ("n_features_in_", "n_outputs_", "n_recordings_"):
            require_int(meta, key, low=1)
        require_int(meta, "y_ndim_", low=1, high=2)
        if meta["n_features_in_"] < cls._min_features:
            raise ValueError(
                f"path: field 'n_features_in_' must be at least {cls._min_features} for "
                f"{cls.__name__}"
            )
        est.n_features_in_ = meta["n_features_in_"]
        est.n_params_ = est.n_features_in_ - 1
        est.y_ndim_ = meta["y_ndim_"]
        est.n_outputs_ = meta["n_outputs_"]
        est.n_recordings_ = meta["n_recordings_"]
        if "feature_names_in_" in meta:
            names = meta["feature_names_in_"]
            if (
                not isinstance(names, list)
                or len(names) != est.n_features_in_
                or not all(isinstance(n, str) for n in names)
            ):
                raise ValueError("path: feature_names_in_ does not match n_features_in_")
            est.feature_names_in_ = np.asarray(names, dtype=object)
        return est


def _current_keys(meta: dict) -> dict:
    """Metadata with the keys of the earlier state formats renamed to the current ones."""
    out = {_LEGACY_KEYS.get(k, k): v for k, v in meta.items()}
    if "y_1d" in meta and "y_ndim_" not in meta:  # HMM-GMR's earlier flag
        if not isinstance(meta["y_1d"], bool):
            raise ValueError("path: field 'y_1d' must be true or false")
        out["y_ndim_"] = 1 if meta["y_1d"] else 2
    out.setdefault("y_ndim_", 2)
    return out


def _check_table(X: Any, y: Any = None, **kw: Any) -> tuple[NDArray, NDArray | None]:
    """:func:`asm.table.check_table`, its progress error ending with :data:`SCALER_HINT`."""
    try:
        return check_table(X, y, **kw)
    except ValueError as exc:
        if "progress must lie in [0, 1]" in str(exc):
            raise ValueError(f"{exc}{SCALER_HINT}") from None
        raise


def check_task_params(params: ArrayLike | None, n_params: int) -> NDArray[np.float64]:
    """Check the task parameters of a query: the one rule of every model of :mod:`asm`.

    Parameters
    ----------
    params : array-like of shape (n_params,) or None
        The query's task parameters; ``None`` means none (valid only when ``n_params`` is 0).
    n_params : int
        Number of task parameters seen in fit.

    Returns
    -------
    ndarray of shape (n_params,)
        The parameters as float64.

    Raises
    ------
    ValueError
        Naming ``params``: not real numbers, the wrong number of them, NaN or inf, or beyond
        the magnitude bound of :func:`asm._checks.check_magnitude`.

    Examples
    --------
    >>> check_task_params([0.12], 1)
    array([0.12])
    >>> check_task_params(None, 0)
    array([], dtype=float64)
    >>> check_task_params(None, 1)
    Traceback (most recent call last):
    ...
    ValueError: params: expected 1 task parameter(s) as seen in fit, got none (None)
    """
    h = np.zeros(0) if params is None else query_params(params)
    if h.shape[0] != n_params:
        got = "none (None)" if params is None else str(h.shape[0])
        raise ValueError(f"params: expected {n_params} task parameter(s) as seen in fit, got {got}")
    # a finite sum implies finite entries (NaN/inf propagate); exact check otherwise
    if not math.isfinite(float(h.sum())) and not np.all(np.isfinite(h)):
        raise ValueError("params: expected finite task parameters, got NaN or inf")
    check_magnitude(h, "params")
    return h


def check_named(a: Any, name: str) -> None:
    """Run scikit-learn's ``check_array`` on one argument; its error names the argument.

    ``fit(X, y)`` and ``predict(X)`` first check each argument alone, so that every error
    says which one is wrong (``X: Found array with dim 3 ...``, ``y: Input y contains NaN``);
    scikit-learn's wording is kept after the name. Complex input is refused, never cast.

    Parameters
    ----------
    a : array-like
        ``X`` (2-D) or ``y`` (1-D or 2-D).
    name : {"X", "y"}
        The argument's name.

    Raises
    ------
    TypeError
        If ``a`` is a sparse matrix or holds objects that are not numbers.
    ValueError
        If ``a`` is complex, not numeric (strings, ragged nesting, integers beyond the float
        range), not finite, empty or of the wrong dimension.
    """
    _reject_sparse(a, name)
    try:
        if np.iscomplexobj(a):
            raise ValueError(f"{name}: Complex data not supported; expected real numbers")
        if np.asarray(a).dtype == object:  # Python objects: each must convert to a float
            a = np.asarray(a, dtype=np.float64)
        check_array(a, ensure_2d=name == "X", dtype="numeric", estimator=None, input_name=name)
    except (ValueError, TypeError, OverflowError) as exc:
        # ragged nesting, objects that are not numbers (a TypeError, scikit-learn's
        # convention), ints beyond the float range
        msg = str(exc).split("\n")[0]
        msg = msg if msg.startswith(f"{name}:") else f"{name}: {msg}"
        raise (TypeError if isinstance(exc, TypeError) else ValueError)(msg) from None


def query_params(params: Any) -> NDArray[np.float64]:
    """Task parameters of a query as a flat float64 array, or a ``ValueError`` naming them.

    Strings, complex numbers, objects, ragged nesting and integers beyond the float range
    are refused here, so no error from inside numpy escapes (the length and finiteness are
    checked by the caller).
    """
    what = f"params: expected real task parameters, got {repr(params)[:60]}"
    if isinstance(params, str | bytes):
        raise ValueError(what)
    try:
        complex_ = np.iscomplexobj(params)
        h = np.asarray(params, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(what) from exc
    if complex_:
        raise ValueError(what)
    return h


def restore_on_error(fit: _F) -> _F:
    """Make ``fit`` all-or-nothing: a call that raises leaves the estimator as it was.

    Fitting sets attributes step by step (scikit-learn's ``n_features_in_`` first, then the
    table's bookkeeping, then the model); an input refused half-way would otherwise leave a
    fitted estimator with a mix of old and new state. The attributes are restored from a
    shallow copy of ``__dict__`` taken before the call (``fit`` only ever assigns new
    attributes, it never modifies fitted arrays in place).

    Parameters
    ----------
    fit : callable
        The estimator's ``fit(self, *args, **kwargs)``.

    Returns
    -------
    callable
        The wrapped method (same signature and docstring).
    """

    @functools.wraps(fit)
    def wrapper(self: Any, *args: Any, **kwargs: Any) -> Any:
        saved = self.__dict__.copy()
        try:
            return fit(self, *args, **kwargs)
        except BaseException:
            self.__dict__.clear()
            self.__dict__.update(saved)
            raise

    return wrapper  # type: ignore[return-value]


def progress_error(s: Any) -> ValueError:
    """Build the error for a scalar progress value outside ``[0, 1]`` (or NaN) in ``p(s)``."""
    return ValueError(f"s: expected progress in [0, 1] (finite), got {s!r}")


def progress_array(s: Any) -> NDArray[np.float64]:
    """Progress values ``s`` as float64 after the cheap check of the profile contract.

    Parameters
    ----------
    s : array-like of shape (m,) or scalar
        Progress values ``t / tau`` (dimensionless).

    Returns
    -------
    ndarray of float64, the shape of ``s``

    Raises
    ------
    ValueError
        If ``s`` is complex or not numeric, or holds NaN, inf or a value outside ``[0, 1]``
        (the message names ``s``).
    """
    a = np.asarray(s)
    if a.dtype.kind not in "biuf":
        raise ValueError(f"s: expected real progress values in [0, 1], got dtype {a.dtype}")
    if a.dtype != np.float64:
        a = a.astype(np.float64)
    if a.size and not (a.min() >= 0.0 and a.max() <= 1.0):
        check_progress(a, name="s")  # raises, with the offending range in the message
    return a


def _reject_sparse(a: Any, name: str) -> None:
    if scipy.sparse.issparse(a):
        raise TypeError(
            f"{name}: sparse input is not supported (a table of task parameters and progress "
            f"is dense); pass a dense array, e.g. {name}.toarray()"
        )


def require_shape(
    arrays: dict[str, np.ndarray], name: str, shape: tuple[int, ...], *, bound: float | None = None
) -> NDArray[np.float64]:
    """Fetch a finite float array of an exact shape from loaded state, or raise.

    Its values must be at most ``bound`` in magnitude (default
    :data:`asm._checks.MAGNITUDE_MAX`, the bound on the data ``fit`` accepts); see
    :func:`asm.persistence.require_bounded`.
    """
    return require_bounded(arrays, name, shape, bound=bound)


def check_profile_output(est: ProfileRegressorBase, n_grid: int = 21) -> None:
    """Check that a loaded profile regressor predicts finite values at its own supports.

    Evaluates ``profile(params)`` on ``n_grid`` progress values in ``[0, 1]`` for the task
    parameters of every training recording (``supports_``, or no parameters).

    Raises
    ------
    ValueError
        Naming the recording and the first progress value with a NaN or infinite prediction.
    """
    s = np.linspace(0.0, 1.0, n_grid)
    supports = getattr(est, "supports_", np.zeros((1, est.n_params_)))
    for i, h in enumerate(supports):
        with np.errstate(all="ignore"):
            out = est._make_profile(np.asarray(h, dtype=np.float64))(s)
        bad = ~np.isfinite(out).all(axis=1)
        if bad.any():
            raise ValueError(
                f"path: the loaded {type(est).__name__} predicts NaN or inf for recording "
                f"{i} at progress s = {float(s[np.flatnonzero(bad)[0]]):g} (weights out of the "
                f"range fitting produces)"
            )
