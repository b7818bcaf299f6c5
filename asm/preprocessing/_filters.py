"""Smoothing of the wrench: zero-phase Butterworth low-pass and centred moving average."""

from __future__ import annotations

import functools
import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage, signal

from asm._checks import check_scalar
from asm._recording_types import LibraryBase, RecordingBase
from asm.preprocessing._common import _history, _need_wrench, _over_library

if TYPE_CHECKING:
    from asm.data import Demonstration, DemonstrationLibrary
    from asm.preprocessing._common import Demo

#: Largest relative spread ``(max(dt) - min(dt)) / mean(dt)`` of the sampling intervals
#: accepted as uniform sampling by :func:`lowpass`.
UNIFORM_RTOL = 1e-3


def _uniform_rate(d: Demonstration, what: str) -> float:
    dt = np.diff(d.t)
    mean = float(dt.mean())
    spread = float(dt.max() - dt.min()) / mean
    if spread > UNIFORM_RTOL:
        raise ValueError(
            f"demo: {what} needs uniformly sampled time stamps (relative spread of the "
            f"intervals {spread:.3g} > {UNIFORM_RTOL:g}); resample the recording first"
        )
    return 1.0 / mean


@functools.lru_cache(maxsize=64)
def _butter_sos(order: int, cutoff_hz: float, fs_hz: float) -> NDArray[np.float64]:
    """Butterworth low-pass sections (a pure function of its arguments, so designed once)."""
    return signal.butter(order, cutoff_hz, btype="low", fs=fs_hz, output="sos")


#: Longest moving-average window (s): a day. A longer one averages any recording to its mean,
#: and its half-width times a sample count would overflow the index search.
MAX_WINDOW_S = 86_400.0


def lowpass(demo: Demo, cutoff_hz: float, order: int = 2) -> Demo:
    """Zero-phase Butterworth low-pass filter of the wrench.

    The filter (second-order sections, :func:`scipy.signal.butter`) runs forwards and
    backwards (:func:`scipy.signal.sosfiltfilt`), so there is no delay and the magnitude
    response is the square of the Butterworth one: ``1 / (1 + (f / cutoff_hz)^(2 order))``,
    i.e. -6 dB at the cut-off. The motion is left unchanged.

    Parameters
    ----------
    demo : Demonstration or DemonstrationLibrary
        Uniformly sampled recording(s) (interval spread within :data:`UNIFORM_RTOL`;
        see :func:`resample`) with a wrench.
    cutoff_hz : float
        Cut-off frequency in Hz, ``0 < cutoff_hz < fs / 2`` (the Nyquist frequency).
    order : int, default=2
        Order of the Butterworth filter (each pass), 1 to 20.

    Returns
    -------
    Demonstration or DemonstrationLibrary

    Examples
    --------
    >>> import numpy as np
    >>> from asm.data import Demonstration
    >>> t = np.linspace(0.0, 2.0, 201)  # 100 Hz
    >>> fz = np.where((t > 0.5) & (t < 1.5), 10.0, 0.0)  # one 1 s contact of 10 N
    >>> W = np.column_stack([np.zeros((201, 2)), fz, np.zeros((201, 3))])
    >>> demo = Demonstration(t, np.zeros((201, 1)), W)
    >>> from asm.preprocessing import lowpass
    >>> smooth = lowpass(demo, cutoff_hz=2.0)
    >>> print(np.round(smooth.wrench[100, 2], 1), smooth.metadata["preprocessing"][-1]["op"])
    10.0 lowpass
    """
    cutoff = check_scalar(cutoff_hz, "cutoff_hz", unit="Hz")
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or not 1 <= order <= 20:
        # above order 20 a Butterworth design is numerically meaningless (scipy's own sections
        # lose their accuracy), and no force-sensor pipeline uses one
        raise ValueError(f"order: expected an integer in [1, 20], got {order!r}")

    def one(d: Demonstration) -> Demonstration:
        w = _need_wrench(d, "lowpass")
        fs = _uniform_rate(d, "lowpass")
        if cutoff >= fs / 2:
            raise ValueError(
                f"cutoff_hz: {cutoff:g} Hz must be below the Nyquist frequency {fs / 2:g} Hz "
                f"(sampling rate {fs:g} Hz)"
            )
        sos = _butter_sos(int(order), float(cutoff), float(fs)).copy()  # the cache's stays intact
        try:
            out = signal.sosfiltfilt(sos, w, axis=0)
        except ValueError as exc:
            raise ValueError(
                f"demo: {d.n_samples} samples are too few for a zero-phase order-{order} "
                f"filter ({exc})"
            ) from None
        record = {"op": "lowpass", "cutoff_hz": cutoff, "order": int(order), "fs_hz": fs}
        return d.replace(wrench=out, metadata=_history(d, record))

    return _over_library(demo, one)


def _window_tolerance(t: NDArray, half: float) -> float:
    # inclusive window; the relative slack keeps boundary samples of a uniform grid inside
    return 1e-9 * max(half, float(np.min(np.diff(t))) if t.shape[0] > 1 else half)


def _moving_average_search(x: NDArray, t: NDArray, window_s: float) -> NDArray:
    """Any time grid: window bounds by binary search, sums by a cumulative sum."""
    half = 0.5 * window_s
    tol = _window_tolerance(t, half)
    lo = np.searchsorted(t, t - half - tol, side="left")
    hi = np.searchsorted(t, t + half + tol, side="right")
    ref = x.mean(axis=0)  # centring keeps the cumulative sum small (precision)
    c = np.vstack([np.zeros((1, x.shape[1])), np.cumsum(x - ref, axis=0)])
    return (c[hi] - c[lo]) / (hi - lo)[:, None] + ref


def _moving_average(x: NDArray, t: NDArray, window_s: float) -> NDArray:
    T = t.shape[0]
    if T < 3:
        return _moving_average_search(x, t, window_s)
    dt = np.diff(t)
    h0 = float(dt.mean())
    if float(dt.max() - dt.min()) > 1e-9 * h0:
        return _moving_average_search(x, t, window_s)
    # uniform grid: the same inclusive window is 2 k + 1 samples, cut at the ends
    half = 0.5 * window_s
    k = math.floor((half + _window_tolerance(t, half)) / h0)
    if k == 0:
        return x.copy()
    size = 2 * k + 1
    # a copy with channels in rows, so the filter runs over contiguous memory
    xt = np.array(x.T, order="C")
    ref = xt.mean(axis=1, keepdims=True)
    xt -= ref
    sums = ndimage.uniform_filter1d(xt, size=size, axis=1, mode="constant")
    i = np.arange(T)
    counts = np.minimum(i, k) + np.minimum(T - 1 - i, k) + 1
    sums *= size / counts
    sums += ref
    return np.ascontiguousarray(sums.T)


def moving_average(
    x: Demonstration | DemonstrationLibrary | ArrayLike,
    window_s: float = 0.030,
    *,
    t: ArrayLike | None = None,
    dt: float | None = None,
) -> Any:
    """Centred moving average over a time window (Girgin and Ugur, §III-B, use 30 ms).

    Each sample becomes the mean of all samples whose time lies within ``± window_s / 2`` of
    it (inclusive). On a uniform grid with interval ``h`` that is ``2 * floor(window_s /
    (2 h)) + 1`` samples (31 at 1 kHz for 30 ms); the average is centred, hence zero-phase.
    Near the ends the window is cut to the available samples (no padding). Non-uniform time
    stamps are handled by the same rule.

    Parameters
    ----------
    x : Demonstration, DemonstrationLibrary or array-like of shape (T,) or (T, c)
        A recording (its wrench is smoothed; the motion is kept) or an array of samples.
    window_s : float, default=0.030
        Window length in seconds, in ``(0, MAX_WINDOW_S]``.
    t : array-like of shape (T,), optional
        Time stamps (s) of an array ``x``. Exactly one of ``t`` and ``dt`` for arrays.
    dt : float, optional
        Sampling interval (s) of an array ``x``.

    Returns
    -------
    Demonstration, DemonstrationLibrary or ndarray
        Same type (and shape) as ``x``.

    References
    ----------
    Girgin and Ugur, §III-B: the self-motion compensation (measurements averaged with a
    moving window of 30 ms and subtracted from the same trajectory run without contact).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.data import Demonstration
    >>> t = np.linspace(0.0, 2.0, 201)  # 100 Hz
    >>> fz = np.where((t > 0.5) & (t < 1.5), 10.0, 0.0)  # one 1 s contact of 10 N
    >>> W = np.column_stack([np.zeros((201, 2)), fz, np.zeros((201, 3))])
    >>> demo = Demonstration(t, np.zeros((201, 1)), W)
    >>> from asm.preprocessing import moving_average
    >>> avg = moving_average(demo, window_s=0.03)
    >>> print(np.round(avg.wrench[49:53, 2], 2))
    [ 0.    3.33  6.67 10.  ]
    >>> print(np.round(moving_average([0.0, 3.0, 0.0, 3.0], 0.03, dt=0.01), 2))
    [1.5 1.  2.  1.5]
    """
    w = check_scalar(window_s, "window_s", high=MAX_WINDOW_S, unit="s")
    if isinstance(x, (RecordingBase, LibraryBase)):
        if t is not None or dt is not None:
            raise ValueError("t, dt: only for arrays; a recording carries its time stamps")

        def one(d: Demonstration) -> Demonstration:
            y = _need_wrench(d, "moving_average")
            out = _moving_average(y, np.asarray(d.t), w)
            return d.replace(
                wrench=out, metadata=_history(d, {"op": "moving_average", "window_s": w})
            )

        return _over_library(x, one)
    arr = np.asarray(x)
    if arr.dtype == object or not np.issubdtype(arr.dtype, np.number):
        raise ValueError(f"x: expected a numeric array, got dtype {arr.dtype}")
    arr = arr.astype(np.float64)
    if arr.ndim not in (1, 2) or arr.shape[0] == 0:
        raise ValueError(f"x: expected a non-empty array of shape (T,) or (T, c), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("x: expected finite values, got NaN or inf")
    if (t is None) == (dt is None):
        raise ValueError("t, dt: give exactly one of them for an array x")
    if dt is not None:
        tt = np.arange(arr.shape[0]) * check_scalar(dt, "dt", unit="s")
    else:
        tt = np.asarray(t, dtype=np.float64)
        if tt.shape != (arr.shape[0],):
            raise ValueError(f"t: expected shape ({arr.shape[0]},) to match x, got {tt.shape}")
        if not np.all(np.isfinite(tt)) or not np.all(np.diff(tt) > 0):
            raise ValueError("t: expected finite, strictly increasing time stamps")
    out = _moving_average(arr.reshape(arr.shape[0], -1), tt, w)
    return out.reshape(arr.shape)
