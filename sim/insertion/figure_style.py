"""One look for every insertion figure (and ``asm demo``'s): colours, greys, the display filter.

- :data:`COLORS` / :data:`LABELS`: one colour and one legend name per method;
- :func:`depth_grey`: library recordings in greys, **deeper = darker**, in every figure;
- :func:`display_filtered`: the measured wrench as drawn (a zero-phase Butterworth low-pass,
  :data:`DISPLAY_CUTOFF_HZ`); every number printed on a figure (an RMSE) is computed on the
  raw signal, the filter only serves the eye;
- :func:`reference_line`: a reference drawn on top of what was measured, with a white halo;
- :func:`save_figure`: tight layout, saved whole, closed (:mod:`sim.study`, re-exported).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim.study import save_figure  # shared by every experiment, re-exported

__all__ = [
    "CH",
    "COLORS",
    "DISPLAY_CUTOFF_HZ",
    "DISPLAY_FILTER",
    "LABELS",
    "UNITS",
    "channel_rmse",
    "depth_grey",
    "display_filtered",
    "measured_line",
    "reference_line",
    "save_figure",
]

CH = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
#: units of the wrench channels
UNITS = ("N", "N", "N", "N·m", "N·m", "N·m")
#: one colour per method, the same in every figure (``asm demo``'s too)
COLORS = {
    "lwr": "tab:blue",
    "nearest": "tab:red",
    "nearest_lower": "tab:orange",
    "nearest_upper": "tab:pink",
    "gmr": "tab:purple",
    "interp-gmr": "tab:purple",
    "stored": "tab:brown",
}
#: what each method's reference is, for legends
LABELS = {
    "lwr": "generalized (LWR)",
    "nearest": "nearest demonstration",
    "nearest_lower": "nearest, shallower",
    "nearest_upper": "nearest, deeper",
    "gmr": "interpolated HMM-GMR",
    "interp-gmr": "interpolated HMM-GMR",
    "stored": "stored profile",
}
#: cut-off (Hz) of the low-pass the measured wrench is drawn through
DISPLAY_CUTOFF_HZ = 20.0
#: what the figures say about it (legends, titles)
DISPLAY_FILTER = f"{DISPLAY_CUTOFF_HZ:g} Hz zero-phase Butterworth low-pass (filtfilt)"
_ORDER = 2  # filtfilt doubles it: 4th order, no phase lag


def display_filtered(t: ArrayLike, y: ArrayLike, cutoff_hz: float = DISPLAY_CUTOFF_HZ):
    """Return ``y`` low-passed for display (zero-phase Butterworth, ``scipy.signal.filtfilt``).

    Parameters
    ----------
    t : array_like, shape (T,)
        Sample times (s), evenly spaced.
    y : array_like, shape (T,) or (T, k)
        The signal (filtered along its first axis).
    cutoff_hz : float, default=DISPLAY_CUTOFF_HZ
        Cut-off frequency (Hz).

    Returns
    -------
    ndarray
        The filtered signal, the shape of ``y``; ``y`` itself (as an array) when it is too
        short to filter or sampled too slowly for the cut-off.
    """
    from scipy.signal import butter, filtfilt

    t, y = np.asarray(t, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if len(t) < 2:
        return y
    fs = 1.0 / float(np.median(np.diff(t)))
    b, a = butter(_ORDER, cutoff_hz, fs=fs) if 0 < cutoff_hz < fs / 2 else (None, None)
    if b is None or len(t) <= 3 * max(len(a), len(b)):
        return y
    return filtfilt(b, a, y, axis=0)


def depth_grey(depth: float, depths: ArrayLike) -> str:
    """Grey of a library recording: the shallowest light, the deepest dark (matplotlib grey).

    Parameters
    ----------
    depth : float
        The recording's hole depth (m).
    depths : array_like
        All depths of the library (m).

    Returns
    -------
    str
        A matplotlib grey level, ``"0.75"`` (shallowest) to ``"0.15"`` (deepest).

    Examples
    --------
    >>> from sim.insertion.figure_style import depth_grey
    >>> depth_grey(0.04, [0.04, 0.10, 0.16]), depth_grey(0.16, [0.04, 0.10, 0.16])
    ('0.750', '0.150')
    """
    d = np.asarray(depths, dtype=np.float64)
    lo, hi = float(d.min()), float(d.max())
    frac = 0.0 if hi == lo else (float(depth) - lo) / (hi - lo)
    return f"{0.75 - 0.6 * frac:.3f}"


def reference_line(ax: Any, t: ArrayLike, y: ArrayLike, color: str, **kw: Any) -> Any:
    """Draw a reference dashed, on top of the measured traces, with a white halo.

    The reference goes through :func:`display_filtered` too: a smooth model profile is left
    as it is, a recorded one (the nearest demonstration's wrench) loses its ripple.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    t, y : array_like
        Times (s) and the reference.
    color : str
        The method's colour.
    **kw
        Passed to ``ax.plot`` (e.g. ``label``).

    Returns
    -------
    matplotlib.lines.Line2D
    """
    from matplotlib import patheffects

    halo = [patheffects.withStroke(linewidth=3.2, foreground="white")]
    style = {"lw": 1.5, "zorder": 4, "path_effects": halo, **kw}
    return ax.plot(t, display_filtered(t, y), "--", color=color, **style)[0]


def measured_line(
    ax: Any, t: ArrayLike, y: ArrayLike, color: str, x: ArrayLike | None = None, **kw: Any
) -> Any:
    """Draw a measured signal: raw, pale, and :func:`display_filtered` over it.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    t, y : array_like
        Sample times (s) and the signal.
    color : str
    x : array_like, optional
        Abscissa (e.g. the progress ``s``); default ``t``.
    **kw
        Passed to ``ax.plot`` for the filtered line (e.g. ``label``, ``lw``).

    Returns
    -------
    matplotlib.lines.Line2D
        The filtered line (the one to put in a legend).
    """
    t, y = np.asarray(t), np.asarray(y)
    x = t if x is None else np.asarray(x)
    ax.plot(x, y, color=color, lw=0.5, alpha=0.18, zorder=2)
    return ax.plot(x, display_filtered(t, y), color=color, **{"lw": 1.1, "zorder": 3, **kw})[0]


def channel_rmse(measured: NDArray[np.float64], reference: NDArray[np.float64]) -> NDArray:
    """RMSE per channel (columns) of the raw measured signal against its reference.

    Examples
    --------
    >>> import numpy as np
    >>> from sim.insertion.figure_style import channel_rmse
    >>> np.round(channel_rmse(np.array([[1.0, 0.0], [3.0, 0.0]]), np.zeros((2, 2))), 3)
    array([2.236, 0.   ])
    """
    d = np.asarray(reference, dtype=np.float64) - np.asarray(measured, dtype=np.float64)
    return np.sqrt(np.mean(d**2, axis=0))
