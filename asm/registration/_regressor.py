r"""The registered regressor: a sensory model fitted on event-registered progress.

:class:`RegisteredRegressor` wraps any sensory model of :mod:`asm` (by default
:class:`asm.lwr_rbf.LWRRBFRegressor`): it finds the event phases of every training
recording (the detectors of :mod:`asm.registration._events`, or the landmarks of a
reference recording located in each one by DTW, :mod:`asm.registration._dtw`), fits the
base model on the registered table ``[params, u]`` (the landmark warp of
:mod:`asm.registration._landmarks`), and learns *where* the events fall as a function of
the task parameters (a small regression of ``e_ik`` over the recordings' parameters,
:data:`WARPS`). A query at new parameters ``h`` first predicts the event phases ``e(h)``,
then answers ``p(s) = p_base(w_h(s))`` with ``w_h`` the warp through ``(e_k(h), m_k)``.
"""

from __future__ import annotations

import bisect
import numbers
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import clone

from asm._loaded_state import json_params, object_from_state, object_state
from asm._profile_base import (
    ProfileFn,
    ProfileRegressorBase,
    check_profile_output,
    progress_array,
    progress_error,
    require_shape,
    restore_on_error,
)
from asm.kernels import lwr_weights, resolve_bandwidth
from asm.persistence import nest_state, require_array, resolve_class, unnest_state
from asm.registration._events import (
    EVENTS,
    _fraction,
    _min_rise,
    detect_contact_onset,
    detect_contact_release,
    detect_force_rise,
)
from asm.registration._landmarks import landmark_warp

__all__ = ["WARPS", "RegisteredRegressor", "RegistrationWarning"]

#: How the event phases are generalized over the task parameters (``warp=``): ``"lwr"`` the
#: tricube locally linear regression of :func:`asm.kernels.lwr_weights` (the LWR of
#: Kramberger et al. 2016, eq. 6, over the recordings' event phases; the nearest recording
#: beyond every kernel): where a new demonstration's event falls; ``"linear"`` one
#: least-squares plane over all recordings; ``"latest"`` the latest event phase among the
#: recordings the same kernel weighs: where the event of the *generalized motion* falls (see
#: :class:`RegisteredRegressor`, Notes).
WARPS = ("latest", "lwr", "linear")
#: Event phases are kept this far inside ``(0, 1)`` when predicted for a query.
_EDGE = 1e-6


class RegistrationWarning(UserWarning):
    """An event was not found in a recording, which then enters the model unregistered.

    Examples
    --------
    >>> import warnings
    >>> import numpy as np
    >>> from asm.registration import RegisteredRegressor, RegistrationWarning
    >>> s = np.linspace(0.0, 1.0, 51)
    >>> X = np.column_stack([np.repeat([1.0, 2.0], 51), np.tile(s, 2)])
    >>> y = np.concatenate([np.where(s > 0.8, 3.0, 0.0), 1.0 - s])  # the second never lands
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     reg = RegisteredRegressor(channel=0).fit(X, y[:, None])
    >>> caught[0].category is RegistrationWarning, reg.detected_.tolist()
    (True, [True, False])
    """


class RegisteredRegressor(ProfileRegressorBase):
    """A sensory model fitted on event-registered progress, with the warp learned over params.

    Parameters
    ----------
    base : estimator or None, default=None
        The sensory model fitted on the registered table ``[params, u]`` (any model of
        :mod:`asm.registry`; cloned); ``None``: ``LWRRBFRegressor()``.
    event : str, tuple of str or callable, default="force_rise"
        The events the recordings are registered on, found in each training recording:
        ``"force_rise"`` the landing (:func:`~asm.registration.detect_force_rise` on channel
        ``channel`` of ``y`` times ``sign``); ``"onset"``, ``"release"`` the contact's start
        and end (:func:`~asm.registration.detect_contact_onset`,
        :func:`~asm.registration.detect_contact_release` on the magnitude of the first three
        channels of ``y``, the forces, or of all when fewer); a tuple of these names, in the
        order they happen (e.g. ``("onset", "release")``); ``"dtw"`` landmarks without a
        detector (the extra ``dtw``): the ``dtw_landmarks`` steepest rises or falls of the
        force magnitude of a reference recording (the one whose task parameters lie nearest
        their mean), located in every recording by DTW of its force magnitude
        (:func:`~asm.registration.dtw_warp`);
        or a callable ``event(s, y) -> phases`` (``s`` of shape ``(T,)``, ``y`` of shape
        ``(T, n_outputs)``) returning ``K`` strictly increasing phases in ``(0, 1)`` (or NaN
        where not found); a callable cannot be saved with :func:`asm.save`.
    channel : int, default=2
        Column of ``y`` that the landing raises (2: the tool ``Fz`` of the wrench).
    sign : {1, -1}, default=1
        Orientation of that column (``-1`` when the landing lowers it).
    fraction, min_rise : float, default=0.5, 1.0
        Level of the force rise that marks the event, between base (0) and end value (1),
        and the smallest rise (units of ``y``, N) that counts (:func:`detect_force_rise`).
    warp : {"latest", "lwr", "linear"}, default="latest"
        How the event phases are generalized over the task parameters (:data:`WARPS`):
        ``"latest"`` where the skill's generalized motion lands (for execution, see Notes),
        ``"lwr"`` where a new demonstration's event falls.
    warp_bandwidth : "auto", float or array-like, default="auto"
        Kernel radius of ``warp="lwr"`` and ``"latest"`` per task parameter (as LWR-RBF's
        ``bandwidth``).
    dtw_landmarks : int, default=1
        With ``event="dtw"``: how many of the reference's steepest slopes are landmarks (at
        least 0.05 of progress apart).
    dtw_window : float or None, default=None
        With ``event="dtw"``: the Sakoe-Chiba band of :func:`~asm.registration.dtw_warp`
        (a fraction of progress), ``None`` for none.

    Attributes
    ----------
    base_ : estimator
        The base model fitted on the registered table.
    supports_ : ndarray of shape (n_recordings, n_params)
        Task parameters of the recordings.
    event_phases_ : ndarray of shape (n_recordings, n_events)
        Event phases found in each recording (the targets where none was found).
    detected_ : ndarray of bool, shape (n_recordings,)
        Whether the events were found; the others enter unregistered (identity warp).
    target_phases_ : ndarray of shape (n_events,)
        Mean event phases of the detected recordings: the registered phases ``u`` of the
        events.
    warp_bandwidth_ : ndarray of shape (n_params,)
        Kernel radius of the warp regression.
    n_features_in_, n_params_, n_outputs_, n_recordings_ : int
    feature_names_in_ : ndarray of str

    Notes
    -----
    Where does the landing fall at a new depth? A new *demonstration* lands near the LWR
    interpolation of the recordings' landing phases (``warp="lwr"``). The skill's
    *generalized motion* lands later: :class:`asm.generalization.MovementGeneralizer` blends
    the recordings' motions with positive kernel weights ``l_i``, and a blend of positions
    ``sum_i l_i z_i(s)`` reaches the blended bottom ``sum_i l_i g_i`` only when every
    ``z_i(s)`` has reached its ``g_i``, i.e. at the latest landing phase among the recordings
    the kernel weighs (``warp="latest"``; with the DMPs' weights blended rather than their
    paths this holds approximately). In closed loop the admittance turns an expected force
    that arrives before the contact into a push towards the bottom, so the reference must
    land where the executed motion does, hence the default ``"latest"``.

    ``predict_events(params)`` gives the predicted event phases at a query,
    ``registered_progress(params, s)`` the warp ``u = w_h(s)``. ``return_std=True`` is the
    base model's spread, warped like its mean.

    References
    ----------
    .. [1] J. O. Ramsay and B. W. Silverman, *Functional Data Analysis*, 2nd ed., Springer,
           2005, ch. 7 "Registration" (landmark registration, §7.3).

    Examples
    --------
    Five recordings whose force steps up by 2 N at a phase that moves with the task
    parameter (0.7025 at ``h = 1`` to 0.9025 at ``h = 5``); at ``h = 2.5`` the model
    predicts the landing at the interpolated 0.7775 (``warp="lwr"``), and its profile rises
    there, within one sample (0.005):

    >>> import numpy as np
    >>> from asm.registration import RegisteredRegressor, detect_force_rise
    >>> from asm.table import stack_table
    >>> s = np.linspace(0.0, 1.0, 201)
    >>> h = [1.0, 2.0, 3.0, 4.0, 5.0]
    >>> y = [np.where(s >= 0.6525 + 0.05 * v, 2.0, 0.0)[:, None] for v in h]
    >>> X, Y = stack_table([[v] for v in h], [s] * 5, y)
    >>> reg = RegisteredRegressor(channel=0, warp="lwr").fit(X, Y)
    >>> reg.target_phases_.round(4), reg.predict_events([2.5]).round(4)
    (array([0.8025]), array([0.7775]))
    >>> round(detect_force_rise(s, reg.profile([2.5])(s)[:, 0]), 3)
    0.777
    """

    def __init__(
        self,
        base: Any = None,
        event: Any = "force_rise",
        channel: int = 2,
        sign: int = 1,
        fraction: float = 0.5,
        min_rise: float = 1.0,
        warp: str = "latest",
        warp_bandwidth: Any = "auto",
        dtw_landmarks: int = 1,
        dtw_window: float | None = None,
    ) -> None:
        self.base = base
        self.event = event
        self.channel = channel
        self.sign = sign
        self.fraction = fraction
        self.min_rise = min_rise
        self.warp = warp
        self.warp_bandwidth = warp_bandwidth
        self.dtw_landmarks = dtw_landmarks
        self.dtw_window = dtw_window

    def _check_hyper(self) -> None:
        if self.base is not None and not (
            hasattr(self.base, "fit") and hasattr(self.base, "profile")
        ):
            raise ValueError(
                f"base: expected a sensory model with fit and profile (e.g. "
                f"LWRRBFRegressor()) or None, got {self.base!r}"
            )
        self._event_names()
        if not isinstance(self.channel, numbers.Integral) or isinstance(self.channel, bool):
            raise ValueError(f"channel: expected a column index of y (int), got {self.channel!r}")
        if isinstance(self.sign, bool) or self.sign not in (1, -1):
            raise ValueError(f"sign: expected 1 or -1, got {self.sign!r}")
        _fraction(self.fraction)
        _min_rise(self.min_rise)
        k = self.dtw_landmarks
        if isinstance(k, bool) or not isinstance(k, numbers.Integral) or not 1 <= k <= 20:
            raise ValueError(f"dtw_landmarks: expected an int in [1, 20], got {k!r}")
        from asm.registration._dtw import _window  # the one check of the band

        try:
            _window(self.dtw_window)
        except ValueError as exc:
            raise ValueError(f"dtw_{exc}") from None
        if not (isinstance(self.warp, str) and self.warp in WARPS):
            raise ValueError(f"warp: expected one of {WARPS}, got {self.warp!r}")

    # ------------------------------------------------------------------ fit
    @restore_on_error
    def fit(self, X: ArrayLike, y: ArrayLike) -> RegisteredRegressor:
        """Detect the events, register the recordings, fit the base model and the warp.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_params + 1)
            Task parameters, then progress ``s`` in ``[0, 1]`` last (:mod:`asm.table`).
        y : array-like of shape (n_samples, n_outputs) or (n_samples,)
            The wrench (N, N m).

        Returns
        -------
        self
        """
        self._check_hyper()
        Xa, ya, bounds = self._validate_fit_table(X, y)
        names = self._event_names()
        if "force_rise" in names and not -ya.shape[1] <= self.channel < ya.shape[1]:
            raise ValueError(
                f"channel: expected a column index of y's {ya.shape[1]} channel(s), got "
                f"{self.channel!r}"
            )
        if names == ("dtw",):
            found = self._dtw_events(Xa, ya, bounds)
        else:
            found = [self._detect(Xa[a:b, -1], ya[a:b], names) for a, b in bounds]
        k = {e.shape[0] for e in found}
        if len(k) != 1:
            raise ValueError(f"event: expected the same number of events per recording, got {k}")
        E = np.vstack(found)
        ok = np.all(np.isfinite(E), axis=1) & np.all(np.diff(E, axis=1) > 0, axis=1)
        ok &= np.all((E > 0) & (E < 1), axis=1)
        if not ok.all():
            missing = np.flatnonzero(~ok).tolist()
            warnings.warn(
                f"event: not found in recording(s) {missing} of {len(bounds)}; they enter the "
                f"model unregistered" + ("" if ok.any() else " (the registration is the identity)"),
                RegistrationWarning,
                stacklevel=3,  # the caller of fit (through restore_on_error)
            )
        m = E[ok].mean(axis=0) if ok.any() else np.zeros(0)
        E = np.where(ok[:, None], E, m) if ok.any() else np.zeros((len(bounds), 0))
        Xr = Xa.copy()
        for (a, b), e in zip(bounds, E, strict=True):
            Xr[a:b, -1] = landmark_warp(Xa[a:b, -1], e, m)
        from asm.lwr_rbf import LWRRBFRegressor  # (asm.lwr_rbf imports nothing from here)

        self.base_ = clone(LWRRBFRegressor() if self.base is None else self.base).fit(Xr, ya)
        self.supports_ = np.array([Xa[a, :-1] for a, _ in bounds]).reshape(len(bounds), -1)
        self.event_phases_, self.detected_, self.target_phases_ = E, ok, m
        self._fit_warp()
        return self

    def _event_names(self) -> tuple[str, ...]:
        """Check ``event``; return its built-in events in order (``()`` for a callable)."""
        ev = self.event
        if callable(ev):
            return ()
        names = (ev,) if isinstance(ev, str) else tuple(ev) if isinstance(ev, list | tuple) else ()
        if (
            not names
            or not all(isinstance(n, str) and n in EVENTS for n in names)
            or ("dtw" in names and len(names) > 1)
        ):
            raise ValueError(
                f"event: expected one of {EVENTS}, a tuple of {EVENTS[:-1]} in the order they "
                f"happen, or a callable event(s, y), got {ev!r}"
            )
        return names

    def _detect(
        self, s: NDArray[np.float64], y: NDArray[np.float64], names: tuple[str, ...]
    ) -> NDArray[np.float64]:
        if callable(self.event):
            return np.asarray(self.event(s, y), dtype=np.float64).reshape(-1)
        kw = {"fraction": self.fraction, "min_rise": self.min_rise}
        forces = y[:, :3]
        find = {
            "force_rise": lambda: detect_force_rise(s, float(self.sign) * y[:, self.channel], **kw),
            "onset": lambda: detect_contact_onset(s, forces, **kw),
            "release": lambda: detect_contact_release(s, forces, **kw),
        }
        return np.array([find[n]() for n in names], dtype=np.float64)

    def _dtw_events(self, X: NDArray, y: NDArray, bounds: list) -> list[NDArray[np.float64]]:
        """Find the reference's landmarks, and where DTW places them in every recording."""
        from asm.registration._dtw import dtw_phases, reference_landmarks

        P = np.array([X[a, :-1] for a, _ in bounds]).reshape(len(bounds), -1)
        r = int(np.argmin(np.linalg.norm(P - P.mean(axis=0), axis=1))) if P.size else 0
        ref = (X[bounds[r][0] : bounds[r][1], -1], y[bounds[r][0] : bounds[r][1], :3])
        marks = reference_landmarks(*ref, int(self.dtw_landmarks))
        if marks.size == 0:
            return [np.full(1, np.nan) for _ in bounds]
        return [
            marks.copy()
            if i == r
            else dtw_phases(X[a:b, -1], y[a:b, :3], *ref, marks, window=self.dtw_window)
            for i, (a, b) in enumerate(bounds)
        ]

    def _fit_warp(self) -> None:
        """Fit the regression of the event phases over the task parameters (:data:`WARPS`)."""
        P, E = self.supports_[self.detected_], self.event_phases_[self.detected_]
        try:
            bw = resolve_bandwidth(self.warp_bandwidth, self.supports_)
        except ValueError as exc:  # its message names "bandwidth"
            raise ValueError(f"warp_{exc}") from None
        self.warp_bandwidth_ = bw
        if self.warp == "linear" and P.shape[0]:
            A = np.column_stack([np.ones(P.shape[0]), P - P.mean(axis=0)])
            self._warp_coef = (np.linalg.lstsq(A, E, rcond=None)[0], P.mean(axis=0))
        self._warp_data = (P, E)

    # ------------------------------------------------------------------ queries
    def predict_events(self, params: ArrayLike | None = None) -> NDArray[np.float64]:
        """Predicted event phases at a query (where the landing falls in ``s``).

        Parameters
        ----------
        params : array-like of shape (n_params_,) or None
            Task parameters (e.g. ``[depth]`` in m).

        Returns
        -------
        ndarray of shape (n_events,)
            Strictly increasing phases in ``(0, 1)``.
        """
        self._require_fitted()
        return self._events(self._check_query(params))

    def _events(self, h: NDArray[np.float64]) -> NDArray[np.float64]:
        P, E = self._warp_data
        m = self.target_phases_
        if m.size == 0 or self.n_params_ == 0:
            return m.copy()
        if self.warp == "linear":
            coef, mean = self._warp_coef
            e = np.r_[1.0, h - mean] @ coef
        else:
            lw = lwr_weights(h, P, self.warp_bandwidth_, degree=1, out_of_range="nearest")
            on = np.abs(lw) > 1e-6 * np.abs(lw).max()  # not a round-off weight at the edge
            e = E[on].max(axis=0) if self.warp == "latest" else lw @ E
        e = np.clip(e, _EDGE, 1.0 - _EDGE)
        return e if np.all(np.diff(e) > 0) else m.copy()

    def registered_progress(self, params: ArrayLike | None, s: ArrayLike) -> NDArray[np.float64]:
        """Return the warp ``u = w_h(s)`` at a query: progress on the base model's axis.

        Parameters
        ----------
        params : array-like of shape (n_params_,) or None
        s : array-like of shape (T,)
            Progress in ``[0, 1]``.

        Returns
        -------
        ndarray of shape (T,)
        """
        return landmark_warp(s, self.predict_events(params), self.target_phases_)

    def _make_profile(self, h: NDArray[np.float64]) -> ProfileFn:
        return _warped(self.base_.profile(h if h.size else None), self._events(h), self)

    def _make_spread(self, h: NDArray[np.float64]) -> Callable[[Any], tuple[NDArray, NDArray]]:
        inner = self.base_.profile(h if h.size else None, return_std=True)
        return _warped(inner, self._events(h), self)

    # ------------------------------------------------------------------ persistence
    def _get_state(self) -> tuple[dict[str, np.ndarray], dict]:
        self._require_fitted()
        arrays: dict[str, np.ndarray] = {}
        meta: dict[str, Any] = {  # the base's format, the base model stored as "base"
            "params": json_params(self, skip=("base",)),
            "n_features_in_": int(self.n_features_in_),
            "y_ndim_": int(self.y_ndim_),
            "n_outputs_": int(self.n_outputs_),
            "n_recordings_": int(self.n_recordings_),
        }
        if hasattr(self, "feature_names_in_"):
            meta["feature_names_in_"] = [str(n) for n in self.feature_names_in_]
        b_arrays, b_meta = object_state(self.base_)
        arrays.update(nest_state("base", b_arrays))
        meta["base"] = {
            "module": type(self.base_).__module__,
            "class": type(self.base_).__qualname__,
            "state": b_meta,
        }
        arrays["supports_"] = self.supports_
        arrays["event_phases_"] = self.event_phases_
        arrays["detected_"] = self.detected_
        arrays["target_phases_"] = self.target_phases_
        return arrays, meta

    @classmethod
    def _from_state(cls, arrays: dict[str, np.ndarray], meta: dict) -> RegisteredRegressor:
        """Rebuild a fitted model: its base model, the events, and the warp regression."""
        est = cls._base_from_state(meta)
        est._check_hyper()
        bm = meta.get("base")
        if not isinstance(bm, dict):
            raise ValueError("path: RegisteredRegressor state lacks its base model")
        bcls = resolve_class(bm.get("module"), bm.get("class"))
        est.base_ = object_from_state(bcls, unnest_state("base", arrays), bm.get("state", {}))
        est.base = clone(est.base_)
        n, p = est.n_recordings_, est.n_params_
        if (est.base_.n_params_, est.base_.n_outputs_) != (p, est.n_outputs_):
            raise ValueError("path: the base model's table does not match the registered one")
        est.supports_ = require_shape(arrays, "supports_", (n, p))
        m = require_array(arrays, "target_phases_", ndim=1).astype(np.float64)
        E = require_shape(arrays, "event_phases_", (n, m.shape[0]))
        ok = require_array(arrays, "detected_", ndim=1).astype(bool)
        if ok.shape != (n,):
            raise ValueError(f"path: array 'detected_' must have shape ({n},)")
        for name, a in (("target_phases_", m[None, :]), ("event_phases_", E)):
            if a.size and not (np.all((a > 0) & (a < 1)) and np.all(np.diff(a, axis=1) > 0)):
                raise ValueError(f"path: array {name!r} must hold increasing phases in (0, 1)")
        est.event_phases_, est.detected_, est.target_phases_ = E, ok, m
        est._fit_warp()
        check_profile_output(est)
        return est


def _warped(inner: Callable[[Any], Any], events: NDArray[np.float64], est: Any) -> ProfileFn:
    """``p(s) = inner(w(s))`` with the warp through ``(events, est.target_phases_)``."""
    xk = np.r_[0.0, events, 1.0]
    yk = np.r_[0.0, est.target_phases_, 1.0]
    slope = (np.diff(yk) / np.diff(xk)).tolist()
    xs, ys = xk.tolist(), yk.tolist()
    last = len(xs) - 2

    def p(s: Any) -> Any:
        if isinstance(s, float | int):
            if not 0.0 <= s <= 1.0:  # False for NaN too
                raise progress_error(s)
            i = min(bisect.bisect_right(xs, s) - 1, last)
            return inner(min(ys[i] + (s - xs[i]) * slope[i], 1.0))
        return inner(np.interp(progress_array(s), xk, yk))

    return p
