r"""Alignment on events: landmark registration of a library's recordings over progress.

A sensory model indexed by progress ``s = t / tau`` blends what its recordings do at the
same ``s``. When an event moves in ``s`` with the task parameters -- the peg landing on the
bottom of the hole falls at ``s = 0.916`` at 12 cm and ``0.937`` at 14 cm in the insertion
audit -- the generalized profile holds two half steps, a ramp no real landing produces.

Landmark registration (Ramsay and Silverman, *Functional Data Analysis*, 2nd ed., Springer
2005, ch. 7 "Registration", §7.3) removes that phase variation: each recording ``i`` gets a
monotone warp ``u = w_i(s)`` that maps its event phases ``e_i1 < ... < e_iK`` onto the mean
event phases ``m_1 < ... < m_K`` of the library, with ``w_i(0) = 0`` and ``w_i(1) = 1``;
here the warp is piecewise linear through the knots ``(0, 0), (e_ik, m_k), (1, 1)``
(:func:`landmark_warp`). The registered recordings share their events at ``u = m_k``, so a
model fitted over ``u`` keeps each event's shape (a step stays a step).

:class:`RegisteredRegressor` wraps any sensory model of :mod:`asm` (by default
:class:`asm.lwr_rbf.LWRRBFRegressor`): it detects the event(s) in every training recording,
fits the base model on the registered table ``[params, u]``, and learns *where* the events
fall as a function of the task parameters (a small regression of ``e_ik`` over the
recordings' parameters, :data:`WARPS`). A query at new parameters ``h`` first predicts the
event phases ``e(h)``, then answers ``p(s) = p_base(w_h(s))`` with ``w_h`` the warp through
``(e_k(h), m_k)``.

The landing detector (:func:`detect_force_rise`) uses the **axial force rise**, not the
position: the estimator table holds progress and the wrench only (no pose), and the force
rise is the feature the sensory model must reproduce. In the LWR-4's replayed recordings
(wrench estimated from joint torques, low-pass filtered) the force rises about 40 ms after
the tool first comes within 1 mm of its final position (17 ms after 0.1 mm), so a position
landmark would align the recordings' poses but leave the force steps apart.
:func:`detect_position_landing` (the first sample within a tolerance of the final position
along an axis, default the tool ``z``) is offered for recordings that hold a pose
(:func:`library_event_phases`).

Dynamic time warping is not offered: no well-kept DTW library is a dependency of asm.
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

__all__ = [
    "EVENTS",
    "WARPS",
    "RegisteredRegressor",
    "RegistrationWarning",
    "detect_force_rise",
    "detect_position_landing",
    "landmark_register",
    "landmark_warp",
    "library_event_phases",
]

#: Built-in event detectors of :class:`RegisteredRegressor` (``event=``).
EVENTS = ("force_rise",)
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
    """An event was not found in a recording, which then enters the model unregistered."""


# ----------------------------------------------------------------------------- detectors
def detect_force_rise(
    s: ArrayLike, force: ArrayLike, *, fraction: float = 0.5, min_rise: float = 1.0
) -> float:
    """Phase of the force's last rise to the level it ends at (the landing), or NaN.

    The landing is the force's rise from the bore to the press on the bottom that ends the
    recording. With the base the smallest value of ``force`` and the end value the median of
    its last ``max(1, T // 50)`` samples, the event is the **last upward crossing** of the
    level ``base + fraction (end - base)``, located between the two samples that bracket it
    by linear interpolation (exact for a force that is piecewise linear between samples; for
    a step between two samples it lies between them). Taking the last crossing, not the
    first nor the largest peak, ignores the spikes of the entry and of a jam in the bore
    that fall back below the level (seen in the square peg's recordings at 4 and 8 cm,
    whose largest force is not the landing).

    Parameters
    ----------
    s : array-like of shape (T,)
        Progress of the samples, non-decreasing, in ``[0, 1]``.
    force : array-like of shape (T,)
        The force along the axis of the motion (N), oriented so that the landing raises it
        (e.g. the tool ``Fz`` of the insertion; pass ``-F`` for the opposite sign).
    fraction : float, default=0.5
        Level of the crossing between base (0) and end value (1), in ``(0, 1)``.
    min_rise : float, default=1.0
        Smallest rise ``end - base`` that counts as a landing (the units of ``force``, N):
        a force that only wanders with its noise has none.

    Returns
    -------
    float
        The event's phase in ``(0, 1)``; NaN when the force ends less than ``min_rise`` above
        its base, or the crossing lies at ``s = 0`` or ``s = 1``.

    Examples
    --------
    >>> s = np.linspace(0, 1, 11)
    >>> round(detect_force_rise(s, np.where(s >= 0.65, 3.0, 0.0)), 9)  # a step: mid-sample
    0.65
    >>> bool(np.isnan(detect_force_rise(s, 1.0 - s)))  # it ends at its lowest
    True
    """
    s, f = _series(s, "s"), _series(force, "force")
    if f.shape != s.shape:
        raise ValueError(f"force: expected {s.shape[0]} samples to match s, got {f.shape[0]}")
    frac = _fraction(fraction)
    end = float(np.median(f[-max(1, f.shape[0] // 50) :]))
    base = float(f.min())
    if not (isinstance(min_rise, numbers.Real) and 0 <= min_rise < np.inf):
        raise ValueError(f"min_rise: expected a force >= 0 in the units of y, got {min_rise!r}")
    if not (end > base and end - base >= min_rise):
        return float("nan")
    level = base + frac * (end - base)
    below = np.flatnonzero(f < level)
    if below.size == 0 or below[-1] == f.shape[0] - 1:
        return float("nan")
    j = int(below[-1])
    f0, f1 = float(f[j]), float(f[j + 1])
    e = float(s[j]) + (level - f0) / (f1 - f0) * float(s[j + 1] - s[j])
    return e if 0.0 < e < 1.0 else float("nan")


def detect_position_landing(s: ArrayLike, position: ArrayLike, *, tolerance: float = 1e-3) -> float:
    """Phase of the first sample within ``tolerance`` of the final position, or NaN.

    Parameters
    ----------
    s : array-like of shape (T,)
        Progress of the samples in ``[0, 1]``.
    position : array-like of shape (T,)
        Position along the axis of the motion (m), e.g. the tool ``z``.
    tolerance : float, default=1e-3
        Distance to the final position that counts as arrived (m), positive.

    Returns
    -------
    float
        ``s`` of that sample; NaN if it is the first or the last sample.
    """
    s, z = _series(s, "s"), _series(position, "position")
    if z.shape != s.shape:
        raise ValueError(f"position: expected {s.shape[0]} samples to match s, got {z.shape[0]}")
    if not (isinstance(tolerance, numbers.Real) and 0 < float(tolerance) < np.inf):
        raise ValueError(f"tolerance: expected a positive distance in m, got {tolerance!r}")
    e = float(s[np.flatnonzero(np.abs(z - z[-1]) <= float(tolerance))[0]])
    return e if 0.0 < e < 1.0 else float("nan")


def library_event_phases(
    library: Any, *, by: str = "force", channel: int = 2, axis: int = 2, **detector: Any
) -> NDArray[np.float64]:
    """Landing phase of every recording of a :class:`asm.data.DemonstrationLibrary`.

    Parameters
    ----------
    library : DemonstrationLibrary
        Recordings with a wrench (``by="force"``) or positions (``by="position"``).
    by : {"force", "position"}, default="force"
        :func:`detect_force_rise` on wrench channel ``channel`` (default 2, the tool
        ``Fz``) or :func:`detect_position_landing` on position axis ``axis`` (default 2,
        ``z``).
    channel, axis : int, default=2
    **detector
        Passed to the detector (``fraction``, ``min_rise``; ``tolerance``).

    Returns
    -------
    ndarray of shape (n_demos,)
        Phases in ``(0, 1)``, NaN where no landing was found.
    """
    if by not in ("force", "position"):
        raise ValueError(f"by: expected 'force' or 'position', got {by!r}")
    find = detect_force_rise if by == "force" else detect_position_landing
    col = [d.wrench[:, channel] if by == "force" else d.positions[:, axis] for d in library]
    return np.array([find(d.progress, x, **detector) for d, x in zip(library, col, strict=True)])


# ----------------------------------------------------------------------------- the warp
def landmark_warp(s: ArrayLike, events: ArrayLike, targets: ArrayLike) -> NDArray[np.float64]:
    """Monotone piecewise-linear warp of progress mapping event phases onto target phases.

    ``u = w(s)`` is linear between the knots ``(0, 0), (events[k], targets[k]), (1, 1)``
    (Ramsay and Silverman 2005, ch. 7, landmark registration).

    Parameters
    ----------
    s : array-like of shape (T,)
        Progress in ``[0, 1]``.
    events, targets : array-like of shape (K,)
        Strictly increasing phases in ``(0, 1)``: where the events fall in this recording,
        and where they are to fall (``K = 0``: the identity).

    Returns
    -------
    ndarray of shape (T,)
        Registered progress ``u`` in ``[0, 1]``.
    """
    e, m = _knots(events, "events"), _knots(targets, "targets")
    if e.shape != m.shape:
        raise ValueError(f"targets: expected {e.shape[0]} phases to match events, got {m.shape[0]}")
    sv = progress_array(np.asarray(s, dtype=np.float64))
    return np.interp(sv, np.r_[0.0, e, 1.0], np.r_[0.0, m, 1.0])


def landmark_register(
    progress: list[ArrayLike], events: ArrayLike, targets: ArrayLike | None = None
) -> tuple[list[NDArray[np.float64]], NDArray[np.float64]]:
    """Register recordings on their events: each one's progress warped onto common phases.

    Parameters
    ----------
    progress : list of array-like of shape (T_i,)
        Progress of each recording.
    events : array-like of shape (n_recordings, K)
        Event phases of each recording (rows strictly increasing in ``(0, 1)``).
    targets : array-like of shape (K,), optional
        Phases to map the events onto; default their mean over the recordings (the
        structural mean of Ramsay and Silverman 2005, §7.3).

    Returns
    -------
    u : list of ndarray of shape (T_i,)
        Registered progress of each recording.
    targets : ndarray of shape (K,)
    """
    E = np.asarray(events, dtype=np.float64)
    if E.ndim == 1:
        E = E[:, None]
    if E.ndim != 2 or E.shape[0] != len(progress):
        raise ValueError(
            f"events: expected shape ({len(progress)}, K), one row per recording, got {E.shape}"
        )
    m = E.mean(axis=0) if targets is None else np.asarray(targets, dtype=np.float64)
    return [landmark_warp(p, e, m) for p, e in zip(progress, E, strict=True)], m


# ----------------------------------------------------------------------------- estimator
class RegisteredRegressor(ProfileRegressorBase):
    """A sensory model fitted on event-registered progress, with the warp learned over params.

    Parameters
    ----------
    base : estimator or None, default=None
        The sensory model fitted on the registered table ``[params, u]`` (any model of
        :mod:`asm.registry`; cloned); ``None``: ``LWRRBFRegressor()``.
    event : "force_rise" or callable, default="force_rise"
        The event detector, run on each training recording: ``"force_rise"``
        (:func:`detect_force_rise` on channel ``channel`` of ``y`` times ``sign``), or a
        callable ``event(s, y) -> phases`` (``s`` of shape ``(T,)``, ``y`` of shape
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
    ) -> None:
        self.base = base
        self.event = event
        self.channel = channel
        self.sign = sign
        self.fraction = fraction
        self.min_rise = min_rise
        self.warp = warp
        self.warp_bandwidth = warp_bandwidth

    def _check_hyper(self) -> None:
        if self.base is not None and not (
            hasattr(self.base, "fit") and hasattr(self.base, "profile")
        ):
            raise ValueError(
                f"base: expected a sensory model with fit and profile (e.g. "
                f"LWRRBFRegressor()) or None, got {self.base!r}"
            )
        if not (callable(self.event) or (isinstance(self.event, str) and self.event in EVENTS)):
            raise ValueError(
                f"event: expected one of {EVENTS} or a callable event(s, y), got {self.event!r}"
            )
        if not isinstance(self.channel, numbers.Integral) or isinstance(self.channel, bool):
            raise ValueError(f"channel: expected a column index of y (int), got {self.channel!r}")
        if isinstance(self.sign, bool) or self.sign not in (1, -1):
            raise ValueError(f"sign: expected 1 or -1, got {self.sign!r}")
        _fraction(self.fraction)
        detect_force_rise([0.0, 1.0], [0.0, 0.0], min_rise=self.min_rise)  # checks min_rise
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
        if self.event == "force_rise" and not -ya.shape[1] <= self.channel < ya.shape[1]:
            raise ValueError(
                f"channel: expected a column index of y's {ya.shape[1]} channel(s), got "
                f"{self.channel!r}"
            )
        found = [self._detect(Xa[a:b, -1], ya[a:b]) for a, b in bounds]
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

    def _detect(self, s: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
        if callable(self.event):
            return np.asarray(self.event(s, y), dtype=np.float64).reshape(-1)
        f = float(self.sign) * y[:, int(self.channel)]
        return np.array([detect_force_rise(s, f, fraction=self.fraction, min_rise=self.min_rise)])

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


def _series(a: ArrayLike, name: str) -> NDArray[np.float64]:
    try:
        v = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected real numbers, got {type(a).__name__}") from exc
    if v.ndim != 1 or v.shape[0] < 2 or not np.all(np.isfinite(v)):
        raise ValueError(f"{name}: expected a finite 1-D array of at least 2 samples")
    return v


def _knots(a: ArrayLike, name: str) -> NDArray[np.float64]:
    v = np.asarray(a, dtype=np.float64).reshape(-1)
    if not (np.all((v > 0) & (v < 1)) and np.all(np.diff(v) > 0)):
        raise ValueError(f"{name}: expected strictly increasing phases in (0, 1), got {v}")
    return v


def _fraction(v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, numbers.Real) or not 0 < float(v) < 1:
        raise ValueError(f"fraction: expected a number in (0, 1), got {v!r}")
    return float(v)
