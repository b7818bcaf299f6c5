"""Trials out of long logs: splitting by time windows, a marker or contact, and trimming.

A long log holds several trials (e.g. a robot pushing one block after another, or
inserting a peg several times). :func:`split_trials` cuts one recording into trials, by

- **contact** (onset *and* release, :func:`contact_intervals`),
- a **marker**: a channel holding a trial label (each run of one non-zero value is a trial)
  or the start times of the trials (e.g. the stamps of a marker topic),
- explicit **time windows** ``[(start, stop), ...]``.

:func:`trim` keeps a time window of one recording.

The contact detector is in :mod:`asm.preprocessing._contacts`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from asm._checks import check_scalar
from asm._recording_types import RecordingBase, new_library
from asm.preprocessing._channels import _resolve_channels
from asm.preprocessing._common import _history, _need_wrench
from asm.preprocessing._contacts import (
    _SLACK,
    DEFAULT_CUTOFF_HZ,
    DEFAULT_MIN_CONTACT_S,
    DEFAULT_MIN_GAP_S,
    detect_contacts,
)

if TYPE_CHECKING:
    from asm.data import Demonstration, DemonstrationLibrary

__all__ = [
    "library_from_log",
    "split_trials",
    "trim",
]


def _window_slice(d: Demonstration, start: float, stop: float, arg: str) -> slice:
    t = d.t
    tol = _SLACK * max(1.0, abs(start), abs(stop))
    a = int(np.searchsorted(t, start - tol, side="left"))
    b = int(np.searchsorted(t, stop + tol, side="right"))
    if b - a < 2:
        raise ValueError(
            f"{arg}: the window [{start:.6g}, {stop:.6g}] s holds {max(b - a, 0)} sample(s) of "
            f"the recording (t from {t[0]:.6g} to {t[-1]:.6g} s); expected at least 2"
        )
    return slice(a, b)


def _cut(
    d: Demonstration, sl: slice, record: dict[str, Any], rezero: bool, drop: int | None
) -> Demonstration:
    """Return the samples ``sl`` of ``d`` (time re-zeroed when asked), the step in the history."""
    shift = float(d.t[sl.start]) if rezero else 0.0
    record = {**record, "t_shift": shift}
    w = d.wrench
    names = d.channel_names
    if w is not None and drop is not None:
        keep = [i for i in range(w.shape[1]) if i != drop]
        w = w[:, keep] if keep else None
        names = tuple(names[i] for i in keep)
    return d.replace(
        t=d.t[sl] - shift,
        motion=d.motion[sl] if d.motion.shape[1] else None,
        wrench=None if w is None else w[sl],
        channel_names=names if w is not None else None,
        velocities=d.velocities[sl] if d.has_velocities else None,
        accelerations=d.accelerations[sl] if d.has_accelerations else None,
        metadata=_history(d, record),
    )


def trim(
    demo: Demonstration,
    start: float | None = None,
    stop: float | None = None,
    *,
    rezero: bool = True,
) -> Demonstration:
    """Keep the samples with ``start <= t <= stop`` (inclusive; no interpolation).

    Parameters
    ----------
    demo : Demonstration
    start, stop : float, optional
        Bounds in the recording's time, seconds; default its first and last stamp.
    rezero : bool, default=True
        Shift the time so that the result starts at ``t = 0`` (as
        :func:`~asm.preprocessing.segment_contact` does); the shift is recorded.

    Returns
    -------
    Demonstration
        ``metadata["preprocessing"][-1]`` is ``{"op": "trim", "start_t", "stop_t",
        "t_shift"}`` (original seconds).

    Raises
    ------
    ValueError
        If ``start >= stop`` or fewer than 2 samples lie in the window.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.data import Demonstration
    >>> t = np.linspace(0.0, 2.0, 201)  # 100 Hz
    >>> fz = np.where((t > 0.5) & (t < 1.5), 10.0, 0.0)  # one 1 s contact of 10 N
    >>> W = np.column_stack([np.zeros((201, 2)), fz, np.zeros((201, 3))])
    >>> demo = Demonstration(t, np.zeros((201, 1)), W)
    >>> from asm.preprocessing import trim
    >>> part = trim(demo, 0.5, 1.5)
    >>> print(np.round(part.t[[0, -1]], 2), len(part.t))
    [0. 1.] 101
    """
    if not isinstance(demo, RecordingBase):
        raise ValueError(f"demo: expected a Demonstration, got {type(demo).__name__}")
    lo = float(demo.t[0]) if start is None else _finite(start, "start")
    hi = float(demo.t[-1]) if stop is None else _finite(stop, "stop")
    if not lo < hi:
        raise ValueError(f"start, stop: expected start < stop, got {lo!r} and {hi!r}")
    sl = _window_slice(demo, lo, hi, "start, stop")
    record = {
        "op": "trim",
        "start_t": float(demo.t[sl.start]),
        "stop_t": float(demo.t[sl.stop - 1]),
    }
    return _cut(demo, sl, record, bool(rezero), None)


def _finite(value: Any, name: str) -> float:
    return check_scalar(value, name, low=-math.inf, low_open=True, unit="s")


def _windows_of(value: Any, arg: str) -> list[tuple[float, float]]:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{arg}: expected (start, stop) pairs in seconds, got {value!r}") from exc
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] == 0:
        raise ValueError(
            f"{arg}: expected a non-empty sequence of (start, stop) pairs (s), got shape "
            f"{arr.shape}"
        )
    if not np.all(np.isfinite(arr)) or not np.all(arr[:, 0] < arr[:, 1]):
        raise ValueError(f"{arg}: expected finite pairs with start < stop, got {arr.tolist()}")
    return [(float(a), float(b)) for a, b in arr]


def _marker_windows(d: Demonstration, marker: Any) -> tuple[list[tuple[float, float]], int | None]:
    """Windows from a marker channel (runs of one non-zero value) or from trial start times."""
    if isinstance(marker, str | int | np.integer) and not isinstance(marker, bool):
        w = _need_wrench(d, "split(marker=...)")
        (col,) = _resolve_channels(d, [marker], "marker")
        v = w[:, col]
        edges = np.flatnonzero(np.diff(v) != 0) + 1
        starts = np.r_[0, edges]
        stops = np.r_[edges, v.shape[0]]
        out = [
            (float(d.t[a]), float(d.t[b - 1]))
            for a, b in zip(starts, stops, strict=True)
            if v[a] != 0 and b - a >= 2
        ]
        if not out:
            raise ValueError(
                f"marker: channel {d.channel_names[col]!r} holds no run of a non-zero label "
                "of at least 2 samples; expected a trial label per sample (0 between trials)"
            )
        return out, col
    try:
        times = np.asarray(marker, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"marker: expected a channel name or index, or trial start times (s), got {marker!r}"
        ) from exc
    if times.size == 0 or not np.all(np.isfinite(times)) or not np.all(np.diff(times) > 0):
        raise ValueError(
            f"marker: expected strictly increasing, finite trial start times (s), got "
            f"{times.tolist()}"
        )
    inside = times[(times >= d.t[0]) & (times < d.t[-1])]
    if inside.size != times.size:
        raise ValueError(
            f"marker: start times {times.tolist()} s must lie in the recording "
            f"[{d.t[0]:.6g}, {d.t[-1]:.6g}) s"
        )
    stops = np.r_[times[1:], d.t[-1]]
    return [(float(a), float(b)) for a, b in zip(times, stops, strict=True)], None


def _contact_windows(
    demo: Demonstration,
    contact: float,
    release: float | None,
    keep: tuple[float, float],
    **detector: Any,
) -> tuple[list[tuple[float, float]], list[dict[str, float]]]:
    """Return the trial windows of the contacts (widened by ``keep``) and their onset/release.

    ``keep`` is ``(keep_before_s, keep_after_s)``; ``detector`` holds the arguments of
    :func:`~asm.preprocessing.detect_contacts` (``channels``, ``cutoff_hz``, ...).
    """
    before = check_scalar(keep[0], "keep_before_s", low_open=False, unit="s")
    after = check_scalar(keep[1], "keep_after_s", low_open=False, unit="s")
    times = detect_contacts(demo, contact, release, **detector)
    if times.shape[0] == 0:
        w = _need_wrench(demo, "split")
        cols = _resolve_channels(demo, detector["channels"], "channels")
        peak = float(np.max(np.linalg.norm(w[:, cols], axis=1)))
        raise ValueError(
            f"contact: no contact of at least {detector['min_contact_s']:g} s above "
            f"{contact:g} N found (the largest unfiltered magnitude is {peak:.6g} N)"
        )
    t0, t1 = float(demo.t[0]), float(demo.t[-1])
    wins = [(max(a - before, t0), min(b + after, t1)) for a, b in times]
    extra = [{"onset_t": float(a), "release_t": float(b)} for a, b in times]
    return wins, extra


def _trial_params(params: Any, n: int, by: str) -> list[Mapping[str, float] | None]:
    """Return the task parameters of each of the ``n`` trials (``params`` of split_trials)."""
    per: list[Mapping[str, float] | None]
    if params is None:
        per = [None] * n
    elif callable(params):
        per = [params(i) for i in range(n)]
    elif isinstance(params, Mapping) or not isinstance(params, Sequence):
        raise ValueError(
            f"params: expected one dict per trial (a list) or f(i) -> dict, got "
            f"{type(params).__name__}"
        )
    elif len(params) != n:
        raise ValueError(
            f"params: expected {n} dicts (one per trial found by {by}), got {len(params)}"
        )
    else:
        per = list(params)
    return per


def _cut_trials(
    demo: Demonstration,
    wins: Sequence[tuple[float, float]],
    by: str,
    extra: Sequence[dict[str, float]],
    per: Sequence[Mapping[str, float] | None],
    drop: int | None,
    rezero: bool,
) -> list[Demonstration]:
    """Return the trials at ``wins``, each with its split record and task parameters."""
    out = []
    for i, (a, b) in enumerate(wins):
        sl = _window_slice(demo, a, b, f"{by} (trial {i})")
        record: dict[str, Any] = {
            "op": "split",
            "by": by,
            "trial": i,
            "start_t": float(demo.t[sl.start]),
            "stop_t": float(demo.t[sl.stop - 1]),
            **(extra[i] if extra else {}),
        }
        trial = _cut(demo, sl, record, rezero, drop)
        if per[i] is not None:
            trial = trial.replace(params={**demo.params, **dict(per[i])})  # type: ignore[arg-type]
        out.append(trial)
    return out


def split_trials(
    demo: Demonstration,
    *,
    windows: Sequence[tuple[float, float]] | None = None,
    marker: str | int | ArrayLike | None = None,
    contact: float | None = None,
    release: float | None = None,
    channels: Sequence[str | int] = (0, 1, 2),
    cutoff_hz: float | None = DEFAULT_CUTOFF_HZ,
    min_contact_s: float = DEFAULT_MIN_CONTACT_S,
    min_gap_s: float = DEFAULT_MIN_GAP_S,
    baseline_s: float = 0.0,
    keep_before_s: float = 0.0,
    keep_after_s: float = 0.0,
    params: Sequence[Mapping[str, float]] | Callable[[int], Mapping[str, float]] | None = None,
    rezero: bool = True,
) -> list[Demonstration]:
    """Cut one recording into trials: by time windows, a marker, or contact (exactly one).

    Parameters
    ----------
    demo : Demonstration
        The long log.
    windows : sequence of (float, float), optional
        ``(start, stop)`` of each trial in the recording's time, seconds (inclusive).
    marker : str, int or array-like, optional
        A channel (name or index) with a trial label per sample (each run of one non-zero
        value is a trial, 0 is "between trials"; the channel is removed from the trials'
        wrench), or the trials' start times (s, increasing, e.g. a marker topic's stamps):
        trial ``i`` runs from ``marker[i]`` to ``marker[i + 1]``, the last to the end.
    contact : float, optional
        Onset threshold (N) of :func:`contact_intervals`: one trial per contact, onset to release.
    release : float, optional
        Release threshold (N, default ``contact / 2``).
    channels, cutoff_hz, min_contact_s, min_gap_s, baseline_s
        Of the contact detector (:func:`detect_contacts`); only with ``contact``.
    keep_before_s, keep_after_s : float, default=0.0
        With ``contact``: seconds kept before the onset and after the release (clipped).
    params : sequence of dict or callable, optional
        Task parameters of each trial (one dict per trial, or ``f(i) -> dict``), merged over
        the recording's own. The number of trials must match a sequence.
    rezero : bool, default=True
        Start each trial's time at 0 (the shift is recorded).

    Returns
    -------
    list of Demonstration
        The trials in time order. Each one's ``metadata["preprocessing"][-1]`` is
        ``{"op": "split", "by": "windows" | "marker" | "contact", "trial": i, "start_t",
        "stop_t", "t_shift"}`` (original seconds; ``"onset_t"``, ``"release_t"`` by contact).

    Raises
    ------
    ValueError
        Naming the argument: none or several of ``windows``, ``marker``, ``contact``; a
        window with fewer than 2 samples; no contact found (the message gives the largest
        filtered magnitude); ``params`` of another length than the trials.

    Examples
    --------
    >>> from asm import preprocessing, synthetic
    >>> demo = synthetic.make_insertion_like_demonstrations([0.1], n_samples=100)[0]  # 3 s
    >>> trials = preprocessing.split_trials(demo, windows=[(0.0, 1.0), (1.5, 3.0)])
    >>> [round(trial.duration, 2) for trial in trials]
    [1.0, 1.48]
    """
    if not isinstance(demo, RecordingBase):
        raise ValueError(f"demo: expected a Demonstration, got {type(demo).__name__}")
    given = [
        n
        for n, v in (("windows", windows), ("marker", marker), ("contact", contact))
        if v is not None
    ]
    if len(given) != 1:
        raise ValueError(
            f"windows, marker, contact: expected exactly one way to split, got {given or 'none'}"
        )
    drop: int | None = None
    extra: list[dict[str, float]] = []
    if windows is not None:
        wins = _windows_of(windows, "windows")
        by = "windows"
    elif marker is not None:
        wins, drop = _marker_windows(demo, marker)
        by = "marker"
    else:
        wins, extra = _contact_windows(
            demo,
            contact,  # type: ignore[arg-type]
            release,
            (keep_before_s, keep_after_s),
            channels=channels,
            cutoff_hz=cutoff_hz,
            min_contact_s=min_contact_s,
            min_gap_s=min_gap_s,
            baseline_s=baseline_s,
        )
        by = "contact"
    per = _trial_params(params, len(wins), by)
    return _cut_trials(demo, wins, by, extra, per, drop, bool(rezero))


def library_from_log(
    logs: Demonstration | Sequence[Demonstration],
    *,
    param_names: Sequence[str] | None = None,
    **kwargs: Any,
) -> DemonstrationLibrary:
    """Return a library of the trials cut out of one or several long logs (:func:`split_trials`).

    Parameters
    ----------
    logs : Demonstration or sequence of Demonstration
        The long recording(s), in order.
    param_names : sequence of str, optional
        As in :class:`~asm.data.DemonstrationLibrary`.
    **kwargs
        Passed to :func:`split_trials` for every log (``windows``, ``marker``, ``contact``,
        ``params``, ...).

    Returns
    -------
    DemonstrationLibrary
        The trials of every log, in order.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.data import Demonstration
    >>> t = np.linspace(0.0, 4.0, 401)  # 100 Hz, a log of two pushes of 10 N
    >>> fz = np.where(((t > 0.5) & (t < 1.5)) | ((t > 2.5) & (t < 3.5)), 10.0, 0.0)
    >>> W = np.column_stack([np.zeros((401, 2)), fz, np.zeros((401, 3))])
    >>> log = Demonstration(t, np.zeros((401, 1)), W)
    >>> from asm.preprocessing import library_from_log
    >>> windows, params = [(0.4, 1.6), (2.4, 3.6)], [{"depth": 0.1}, {"depth": 0.2}]
    >>> library = library_from_log(log, windows=windows, params=params)
    >>> print(len(library), library.param_names)
    2 ('depth',)
    """
    if isinstance(logs, RecordingBase):
        logs = [logs]
    if isinstance(logs, str | bytes) or not isinstance(logs, Sequence) or not logs:
        raise ValueError(
            f"logs: expected a Demonstration or a non-empty list of them, got {logs!r}"
        )
    trials: list[Demonstration] = []
    for i, d in enumerate(logs):
        try:
            trials.extend(split_trials(d, **kwargs))
        except ValueError as exc:
            if len(logs) == 1:
                raise
            raise ValueError(f"logs[{i}]: {exc}") from exc
    return new_library(trials, param_names)
