"""Event detectors: where the contact starts, where the peg lands, where the contact ends.

Each detector takes one recording's progress ``s`` and a force and returns the event's phase
in ``(0, 1)``, or NaN where the recording has no such event. The phases are located between
the two samples that bracket the crossing, by linear interpolation: exact for a force that
is piecewise linear between samples, and for a step between two samples the event lies
between them. These are the landmarks of :mod:`asm.registration._landmarks`.

- :func:`detect_force_rise` -- the **landing**: the last rise of the force to the level it
  ends at (the press on the bottom of the hole);
- :func:`detect_contact_onset` and :func:`detect_contact_release` -- the **onset** and the
  **release** of a contact: the first rise of the force magnitude above, and its last fall
  below, a level between the free-motion force and the contact's peak;
- :func:`detect_position_landing` -- the first sample within a tolerance of the final
  position, for recordings that hold a pose.

The detectors work on progress, not time, and do not filter: the estimator table holds no
time stamps. A recording whose approach holds acceleration spikes as large as the contact
is filtered first (:func:`asm.preprocessing.low_pass`), or cut at its contact
(:func:`asm.preprocessing.detect_contacts`, which filters and uses a hysteresis).
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "EVENTS",
    "detect_contact_onset",
    "detect_contact_release",
    "detect_force_rise",
    "detect_position_landing",
    "library_event_phases",
]

#: Built-in event detectors of :class:`~asm.registration.RegisteredRegressor` (``event=``):
#: ``"force_rise"`` the landing (:func:`detect_force_rise`), ``"onset"`` and ``"release"``
#: the contact's start and end (:func:`detect_contact_onset`,
#: :func:`detect_contact_release`), ``"dtw"`` the steepest slopes of a reference recording,
#: located in each recording by dynamic time warping (:func:`asm.registration.dtw_warp`).
EVENTS = ("force_rise", "onset", "release", "dtw")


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
    >>> import numpy as np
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
    _min_rise(min_rise)
    if not (end > base and end - base >= min_rise):
        return float("nan")
    level = base + frac * (end - base)
    below = np.flatnonzero(f < level)
    if below.size == 0 or below[-1] == f.shape[0] - 1:
        return float("nan")
    return _crossing(s, f, int(below[-1]), level)


def detect_contact_onset(
    s: ArrayLike, force: ArrayLike, *, fraction: float = 0.5, min_rise: float = 1.0
) -> float:
    """Phase where a contact starts: the force magnitude's first rise above a level, or NaN.

    With ``m`` the magnitude of ``force`` (its absolute value, or the Euclidean norm of each
    row), its free-motion value the median of the first ``max(1, T // 50)`` samples and its
    peak the largest value, the onset is the **first upward crossing** of the level
    ``free + fraction (peak - free)``, located by linear interpolation between the two
    samples that bracket it.

    Parameters
    ----------
    s : array-like of shape (T,)
        Progress of the samples, non-decreasing, in ``[0, 1]``.
    force : array-like of shape (T,) or (T, k)
        The force (N): one component, or ``k`` components (e.g. ``Fx, Fy, Fz``).
    fraction : float, default=0.5
        Level of the crossing between the free-motion value (0) and the peak (1), in
        ``(0, 1)``.
    min_rise : float, default=1.0
        Smallest rise ``peak - free`` that counts as a contact (N).

    Returns
    -------
    float
        The onset's phase in ``(0, 1)``; NaN when the magnitude rises less than
        ``min_rise``, or the recording starts in contact.

    Examples
    --------
    >>> import numpy as np
    >>> s = np.linspace(0, 1, 101)
    >>> fz = 8.0 * np.clip((s - 0.2) / 0.04, 0, 1) * np.clip((0.74 - s) / 0.04, 0, 1)
    >>> round(detect_contact_onset(s, fz), 9)  # the ramp 0.20 ... 0.24 crosses 4 N at 0.22
    0.22
    >>> round(detect_contact_release(s, fz), 9)  # the ramp 0.70 ... 0.74 falls through 4 N
    0.72
    """
    s, m = _series(s, "s"), _magnitude(force, s.shape[0])
    level = _contact_level(m, m[: max(1, m.shape[0] // 50)], fraction, min_rise)
    if level is None or m[0] >= level:
        return float("nan")
    j = int(np.flatnonzero(m >= level)[0]) - 1
    return _crossing(s, m, j, level)


def detect_contact_release(
    s: ArrayLike, force: ArrayLike, *, fraction: float = 0.5, min_rise: float = 1.0
) -> float:
    """Phase where a contact ends: the force magnitude's last fall below a level, or NaN.

    The mirror of :func:`detect_contact_onset`: the free-motion value is the median of the
    **last** ``max(1, T // 50)`` samples (after the release), and the release is the **last
    downward crossing** of the level ``free + fraction (peak - free)``: the magnitude stays
    below it from there to the end. A contact that lasts to the end (the insertion's press on
    the bottom) has no release.

    Parameters
    ----------
    s : array-like of shape (T,)
        Progress of the samples, non-decreasing, in ``[0, 1]``.
    force : array-like of shape (T,) or (T, k)
        The force (N): one component, or ``k`` components.
    fraction : float, default=0.5
        Level of the crossing between the free-motion value (0) and the peak (1).
    min_rise : float, default=1.0
        Smallest rise ``peak - free`` that counts as a contact (N).

    Returns
    -------
    float
        The release's phase in ``(0, 1)``; NaN when the magnitude rises less than
        ``min_rise`` or the contact lasts to the end.

    Examples
    --------
    >>> import numpy as np
    >>> s = np.linspace(0, 1, 11)
    >>> F = np.zeros((11, 3))
    >>> F[3:7, 2] = -6.0  # a push of 6 N along -z from s = 0.3 to 0.6
    >>> round(detect_contact_onset(s, F), 9), round(detect_contact_release(s, F), 9)
    (0.25, 0.65)
    >>> bool(np.isnan(detect_contact_release(s, np.where(s > 0.5, 5.0, 0.0))))  # no release
    True
    """
    s, m = _series(s, "s"), _magnitude(force, s.shape[0])
    level = _contact_level(m, m[-max(1, m.shape[0] // 50) :], fraction, min_rise)
    if level is None or m[-1] >= level:
        return float("nan")
    return _crossing(s, m, int(np.flatnonzero(m >= level)[-1]), level)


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

    Examples
    --------
    >>> import numpy as np
    >>> s = np.linspace(0, 1, 11)
    >>> z = 0.3 - 0.1 * np.minimum(s / 0.8, 1.0)  # arrives at the bottom at s = 0.8
    >>> round(detect_position_landing(s, z), 9)
    0.8
    >>> bool(np.isnan(detect_position_landing(s, 0.3 - 0.1 * s)))  # arrives at the end
    True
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
    """Event phase of every recording of a :class:`asm.data.DemonstrationLibrary`.

    Parameters
    ----------
    library : DemonstrationLibrary
        Recordings with a wrench (``by`` one of the force events) or positions
        (``by="position"``).
    by : {"force", "onset", "release", "position"}, default="force"
        ``"force"``: the landing, :func:`detect_force_rise` on wrench channel ``channel``
        (default 2, the tool ``Fz``); ``"onset"``, ``"release"``:
        :func:`detect_contact_onset`, :func:`detect_contact_release` on the force magnitude
        of the first three wrench channels (``Fx, Fy, Fz``); ``"position"``:
        :func:`detect_position_landing` on position axis ``axis`` (default 2, ``z``).
    channel, axis : int, default=2
        Wrench channel of ``"force"``, position axis of ``"position"``.
    **detector
        Passed to the detector (``fraction``, ``min_rise``; ``tolerance``).

    Returns
    -------
    ndarray of shape (n_demos,)
        Phases in ``(0, 1)``, NaN where no event was found.

    Examples
    --------
    >>> from asm.synthetic import make_insertion_like_demonstrations
    >>> lib = make_insertion_like_demonstrations([0.05, 0.10], n_samples=400)
    >>> library_event_phases(lib, by="position").round(3)  # within 1 mm of the bottom
    array([0.867, 0.895])
    """
    finders = {
        "force": lambda d: detect_force_rise(d.progress, d.wrench[:, channel], **detector),
        "onset": lambda d: detect_contact_onset(d.progress, d.wrench[:, :3], **detector),
        "release": lambda d: detect_contact_release(d.progress, d.wrench[:, :3], **detector),
        "position": lambda d: detect_position_landing(d.progress, d.positions[:, axis], **detector),
    }
    if by not in finders:
        raise ValueError(f"by: expected one of {tuple(finders)}, got {by!r}")
    return np.array([finders[by](d) for d in library], dtype=np.float64)


def _crossing(s: NDArray, f: NDArray, j: int, level: float) -> float:
    """Phase where ``f`` crosses ``level`` between samples ``j`` and ``j + 1`` (NaN at 0, 1)."""
    f0, f1 = float(f[j]), float(f[j + 1])
    e = float(s[j]) + (level - f0) / (f1 - f0) * float(s[j + 1] - s[j])
    return e if 0.0 < e < 1.0 else float("nan")


def _contact_level(m: NDArray, free: NDArray, fraction: Any, min_rise: Any) -> float | None:
    """Return the crossing level of a contact (``None``: the magnitude does not rise enough)."""
    frac = _fraction(fraction)
    _min_rise(min_rise)
    base, peak = float(np.median(free)), float(m.max())
    if not (peak > base and peak - base >= min_rise):
        return None
    return base + frac * (peak - base)


def _magnitude(force: ArrayLike, T: int) -> NDArray[np.float64]:
    try:
        f = np.asarray(force, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"force: expected real numbers, got {type(force).__name__}") from exc
    if f.ndim not in (1, 2) or f.shape[0] != T or not np.all(np.isfinite(f)):
        raise ValueError(
            f"force: expected finite values of shape ({T},) or ({T}, k) to match s, got {f.shape}"
        )
    return np.abs(f) if f.ndim == 1 else np.linalg.norm(f, axis=1)


def _series(a: ArrayLike, name: str) -> NDArray[np.float64]:
    try:
        v = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected real numbers, got {type(a).__name__}") from exc
    if v.ndim != 1 or v.shape[0] < 2 or not np.all(np.isfinite(v)):
        raise ValueError(f"{name}: expected a finite 1-D array of at least 2 samples")
    return v


def _fraction(v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, numbers.Real) or not 0 < float(v) < 1:
        raise ValueError(f"fraction: expected a number in (0, 1), got {v!r}")
    return float(v)


def _min_rise(v: Any) -> None:
    if not (isinstance(v, numbers.Real) and 0 <= v < np.inf):
        raise ValueError(f"min_rise: expected a force >= 0 in the units of y, got {v!r}")
