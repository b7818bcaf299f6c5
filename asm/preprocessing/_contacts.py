"""Contact detection on a recording's force: hysteresis on the low-pass filtered magnitude.

A plain threshold on the force magnitude finds "contacts" wherever the arm accelerates:
the sensor weighs the tool's mass times its acceleration, a spike of a few tens of
milliseconds that crosses a 1 N threshold as easily as a contact does. The detector here
therefore works on the **low-pass filtered** force magnitude and uses **two thresholds and
two minimum durations**:

1. ``m(t) = || F(t) - F_0 ||`` over the selected channels (by default Fx, Fy, Fz); ``F_0``
   is the mean over the first ``baseline_s`` seconds (a sensor offset), 0 by default.
2. ``m`` is filtered by a zero-phase (forward-backward) second-order Butterworth low-pass at
   ``cutoff_hz`` (default :data:`DEFAULT_CUTOFF_HZ` = 5 Hz). Zero phase: the filter delays
   neither the onset nor the release. A spike of duration ``d`` much shorter than
   ``1 / cutoff_hz`` is spread out and scaled down by roughly ``2 cutoff_hz d`` (0.2 for a
   20 ms spike at 5 Hz); a step (a contact) keeps its height. Non-uniform time stamps are
   interpolated onto a uniform grid for the filter and back.
3. Hysteresis: a contact starts at the first sample where the filtered magnitude exceeds
   ``on`` (N) and ends at the first later sample where it falls below ``off`` (default
   ``on / 2``): noise around one threshold cannot toggle the state.
4. Contacts shorter than ``min_contact_s`` (default :data:`DEFAULT_MIN_CONTACT_S` = 0.2 s)
   are dropped: the transients that survive the filter (an acceleration phase of the arm
   lasts up to about a tenth of a second) are shorter, while the contact phases of the
   tasks here (an insertion, a push) last seconds. Then gaps shorter than ``min_gap_s``
   (default :data:`DEFAULT_MIN_GAP_S` = 0.1 s) are closed: a short loss of contact (a slip,
   the peg bouncing on the chamfer) does not split one trial in two. Dropping first means a
   spike just after a release cannot extend that contact.

Onset and release are sample indices of the recording: onset the first sample above ``on``,
release the first sample below ``off`` after it (the last sample when the contact lasts to
the end of the recording). For a step of height ``A`` filtered at zero phase, the filtered
value crosses ``A / 2`` at the step itself, so with ``on = A / 2`` the onset falls on the
step; a lower ``on`` finds it up to about ``1 / (2 pi cutoff_hz)`` earlier.

:func:`contact_intervals` works on plain arrays (times and forces), so that a recorder can
call it on what it logged (e.g. ``sim.insertion.demonstrator``'s segmentation at the first
contact: ``contact_intervals(t, F, on=2.0)[0, 0]`` is the onset sample).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import signal

from asm._checks import check_scalar
from asm._recording_types import RecordingBase
from asm.preprocessing._channels import _resolve_channels
from asm.preprocessing._common import _need_wrench
from asm.preprocessing._filters import UNIFORM_RTOL, _butter_sos

if TYPE_CHECKING:
    from asm.data import Demonstration

__all__ = [
    "DEFAULT_CUTOFF_HZ",
    "DEFAULT_MIN_CONTACT_S",
    "DEFAULT_MIN_GAP_S",
    "contact_intervals",
    "detect_contacts",
]

#: Default cut-off of the low-pass filter of the force magnitude, Hz.
DEFAULT_CUTOFF_HZ = 5.0
#: Default shortest contact, seconds (shorter ones are taken as transients and dropped).
DEFAULT_MIN_CONTACT_S = 0.2
#: Default shortest gap between two contacts, seconds (shorter gaps are closed).
DEFAULT_MIN_GAP_S = 0.1

#: relative slack of the inclusive time comparisons (a sample exactly at a bound is kept)
_SLACK = 1e-9


def _filtered_magnitude(t: NDArray, m: NDArray, cutoff_hz: float | None) -> NDArray:
    """Zero-phase Butterworth (order 2) low-pass of ``m(t)``; a uniform grid is used inside."""
    if cutoff_hz is None:
        return m
    dt = np.diff(t)
    mean = float(dt.mean())
    uniform = float(dt.max() - dt.min()) / mean <= UNIFORM_RTOL
    fs = 1.0 / mean
    if cutoff_hz >= fs / 2:
        raise ValueError(
            f"cutoff_hz: {cutoff_hz:g} Hz must be below the Nyquist frequency {fs / 2:g} Hz "
            f"(mean sampling rate {fs:g} Hz)"
        )
    sos = _butter_sos(2, float(cutoff_hz), float(fs)).copy()
    grid = t if uniform else t[0] + mean * np.arange(t.shape[0])
    x = m if uniform else np.interp(grid, t, m)
    pad = min(x.shape[0] - 1, 3 * (2 * sos.shape[0] + 1))
    out = signal.sosfiltfilt(sos, x, padlen=pad)
    return out if uniform else np.interp(t, grid, out)


def _hysteresis(m: NDArray, on: float, off: float) -> list[list[int]]:
    """``[onset, release]`` index pairs of ``m > on`` ... ``m < off`` (release T-1 if open)."""
    out: list[list[int]] = []
    k, T = 0, m.shape[0]
    while k < T:
        above = np.flatnonzero(m[k:] > on)
        if above.size == 0:
            break
        start = k + int(above[0])
        below = np.flatnonzero(m[start + 1 :] < off)
        stop = T - 1 if below.size == 0 else start + 1 + int(below[0])
        out.append([start, stop])
        k = stop + 1
    return out


def contact_intervals(
    t: ArrayLike,
    force: ArrayLike,
    *,
    on: float,
    off: float | None = None,
    cutoff_hz: float | None = DEFAULT_CUTOFF_HZ,
    min_contact_s: float = DEFAULT_MIN_CONTACT_S,
    min_gap_s: float = DEFAULT_MIN_GAP_S,
    baseline_s: float = 0.0,
) -> NDArray[np.intp]:
    """Contacts in a force signal: ``[onset, release]`` sample indices (see the module notes).

    Parameters
    ----------
    t : array-like of shape (T,)
        Time stamps, seconds, strictly increasing.
    force : array-like of shape (T,) or (T, k)
        Force components (N); their Euclidean norm is the magnitude (a 1-D array is taken
        as the magnitude itself, signed values by their absolute value).
    on : float
        Onset threshold on the filtered magnitude, N (positive).
    off : float, optional
        Release threshold, N, in ``(0, on]``. Default ``on / 2``.
    cutoff_hz : float or None, default=DEFAULT_CUTOFF_HZ
        Cut-off of the zero-phase low-pass filter of the magnitude (Hz, below the Nyquist
        frequency); ``None`` compares the raw magnitude.
    min_contact_s : float, default=DEFAULT_MIN_CONTACT_S
        Shortest contact kept, seconds (``>= 0``).
    min_gap_s : float, default=DEFAULT_MIN_GAP_S
        Gaps between contacts shorter than this are closed, seconds (``>= 0``).
    baseline_s : float, default=0.0
        When positive, the mean force over the first ``baseline_s`` seconds is subtracted
        before the norm (a sensor offset measured out of contact).

    Returns
    -------
    ndarray of int of shape (n_contacts, 2)
        Onset (first sample above ``on``) and release (first sample below ``off`` after it,
        or ``T - 1`` when the contact lasts to the end), in time order.

    Raises
    ------
    ValueError
        Naming the argument: ``t`` not strictly increasing or fewer than 2 samples,
        ``force`` of the wrong shape or not finite, a threshold or duration out of range,
        ``cutoff_hz`` at or above the Nyquist frequency.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 3, 0.01)
    >>> F = np.where((t >= 1.0) & (t < 2.0), 10.0, 0.0)
    >>> F[50] = 30.0  # a 10 ms acceleration spike at t = 0.5 s
    >>> contact_intervals(t, F, on=5.0).tolist()  # the spike filtered to 3.3 N; release 20 ms late
    [[100, 202]]
    >>> contact_intervals(t, F, on=5.0, off=5.0).tolist()  # both thresholds at half the step
    [[100, 200]]
    """
    tt = np.asarray(t, dtype=np.float64)
    if tt.ndim != 1 or tt.shape[0] < 2:
        raise ValueError(f"t: expected at least 2 time stamps (s) in a 1-D array, got {tt.shape}")
    if not np.all(np.isfinite(tt)) or not np.all(np.diff(tt) > 0):
        raise ValueError("t: expected finite, strictly increasing time stamps (s)")
    f = np.asarray(force, dtype=np.float64)
    if f.ndim not in (1, 2) or f.shape[0] != tt.shape[0]:
        raise ValueError(
            f"force: expected shape ({tt.shape[0]},) or ({tt.shape[0]}, k) to match t, "
            f"got {f.shape}"
        )
    if not np.all(np.isfinite(f)):
        raise ValueError("force: expected finite values, got NaN or inf")
    on_ = check_scalar(on, "on", unit="N")
    off_ = on_ / 2 if off is None else check_scalar(off, "off", high=on_, unit="N (at most on)")
    cut = None if cutoff_hz is None else check_scalar(cutoff_hz, "cutoff_hz", unit="Hz")
    min_c = check_scalar(min_contact_s, "min_contact_s", low_open=False, unit="s")
    min_g = check_scalar(min_gap_s, "min_gap_s", low_open=False, unit="s")
    base = check_scalar(baseline_s, "baseline_s", low_open=False, unit="s")
    f2 = f[:, None] if f.ndim == 1 else f
    if base > 0:
        n_base = int(np.searchsorted(tt, tt[0] + base * (1 + _SLACK), side="right"))
        f2 = f2 - f2[:n_base].mean(axis=0)
    m = np.linalg.norm(f2, axis=1)
    pairs = _hysteresis(_filtered_magnitude(tt, m, cut), on_, off_)
    kept = [p for p in pairs if tt[p[1]] - tt[p[0]] >= min_c * (1 - _SLACK)]
    merged: list[list[int]] = []
    for p in kept:
        if merged and tt[p[0]] - tt[merged[-1][1]] < min_g * (1 - _SLACK):
            merged[-1][1] = p[1]
        else:
            merged.append(list(p))
    return np.asarray(merged, dtype=np.intp).reshape(-1, 2)


def detect_contacts(
    demo: Demonstration,
    on: float,
    off: float | None = None,
    *,
    channels: Sequence[str | int] = (0, 1, 2),
    cutoff_hz: float | None = DEFAULT_CUTOFF_HZ,
    min_contact_s: float = DEFAULT_MIN_CONTACT_S,
    min_gap_s: float = DEFAULT_MIN_GAP_S,
    baseline_s: float = 0.0,
) -> NDArray[np.float64]:
    """Onset and release times of the contacts of a recording (:func:`contact_intervals`).

    Parameters
    ----------
    demo : Demonstration
        A recording with a wrench.
    on, off : float
        Onset and release thresholds on the filtered magnitude, N (``off`` default ``on/2``).
    channels : sequence of str or int, default=(0, 1, 2)
        Channels whose norm is the magnitude (names or indices; by default the forces).
    cutoff_hz, min_contact_s, min_gap_s, baseline_s
        As in :func:`contact_intervals`.

    Returns
    -------
    ndarray of shape (n_contacts, 2)
        ``[onset_t, release_t]`` in the recording's time, seconds.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.data import Demonstration
    >>> t = np.linspace(0.0, 2.0, 201)  # 100 Hz
    >>> fz = np.where((t > 0.5) & (t < 1.5), 10.0, 0.0)  # one 1 s contact of 10 N
    >>> W = np.column_stack([np.zeros((201, 2)), fz, np.zeros((201, 3))])
    >>> demo = Demonstration(t, np.zeros((201, 1)), W)
    >>> from asm.preprocessing import detect_contacts
    >>> print(np.round(detect_contacts(demo, on=5.0), 2))
    [[0.51 1.52]]
    """
    if not isinstance(demo, RecordingBase):
        raise ValueError(f"demo: expected a Demonstration, got {type(demo).__name__}")
    w = _need_wrench(demo, "detect_contacts")
    cols = _resolve_channels(demo, channels, "channels")
    idx = contact_intervals(
        demo.t,
        w[:, cols],
        on=on,
        off=off,
        cutoff_hz=cutoff_hz,
        min_contact_s=min_contact_s,
        min_gap_s=min_gap_s,
        baseline_s=baseline_s,
    )
    return np.asarray(demo.t)[idx].reshape(-1, 2)
