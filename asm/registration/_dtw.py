"""Dynamic time warping of force magnitudes: a monotone warp of progress onto a reference.

The alternative to the landmark warp (:mod:`asm.registration._landmarks`) when the events
of a task are not known in advance: each recording's force magnitude ``m_i(s)`` is aligned
with a reference recording's ``m_r(u)`` by dynamic time warping (Sakoe and Chiba, "Dynamic
programming algorithm optimization for spoken word recognition", IEEE Trans. ASSP 26(1),
1978), computed by dtw-python (T. Giorgino, "Computing and visualizing dynamic time warping
alignments in R: the dtw package", J. Stat. Softw. 31(7), 2009; the optional extra ``dtw``:
``pip install "asm[dtw]"``).

By default the **slopes** ``dm/ds`` are aligned, not the values (derivative DTW: E. Keogh
and M. Pazzani, "Derivative dynamic time warping", SIAM Int. Conf. on Data Mining, 2001).
Plain DTW matches force levels: a recording whose friction is higher (a deeper hole) is
warped to bring its levels onto the reference's, and its landing far from the reference's
(29 samples of 200 for the 4 cm recording of the synthetic insertion library of
``tests/test_registration_dtw.py``, where the slopes put every landing within half a
sample). The price: a stretched profile has its slopes scaled by the rate, so derivative
DTW matches a recording played 17 % slower than the reference within 3 samples where plain
DTW (``derivative=False``) does within half a sample.

The alignment is a path of sample pairs ``(i_p, j_p)``, non-decreasing in both, of least
summed local cost ``|m_i - m_r,j|`` plus a tie-break of ``TIE_BREAK * max|m| * |s_i - u_j|``
that decides between paths matching equally well (where both forces are flat) in favour of
the diagonal. The warp at a recording's sample ``i`` is the mean reference progress over the
pairs that hold ``i``, so it is monotone (non-decreasing) by construction, and it is
resolved to the samples: a shift of a whole number of samples is recovered exactly where the
force varies, any other to within half a sample. Where the force is flat (free motion, a
steady press) the forces say nothing about the timing: there the tie-break keeps the warp
near the identity.

:class:`~asm.registration.RegisteredRegressor` uses it with ``event="dtw"``: the steepest
slopes of a reference recording are its landmarks, and DTW places them in every recording.

dtw-python (1.9) was chosen over tslearn (0.10) and dtaidistance (2.5): it is the reference
implementation of the method (a port of the R package the paper describes, with its step
patterns and windows), returns the alignment path itself, accepts a local cost matrix, and
needs only numpy and scipy, as one binary wheel; tslearn brings numba, statsmodels and
pandas; dtaidistance (numpy only) is a distance library whose warping paths are a side
interface without step patterns. Its step pattern here is ``symmetric2`` (Sakoe and Chiba's
symmetric form, weight 2 on diagonal steps), with a Sakoe-Chiba band (dtw-python's
``slantedband`` window, for recordings of different lengths) when a ``window`` is given.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm._profile_base import progress_array
from asm.registration._events import _magnitude

__all__ = ["dtw_register", "dtw_warp"]

#: Largest number of cells of one DTW cost matrix (samples of the recording times samples of
#: the reference, about 400 MB of doubles); longer recordings are resampled first.
MAX_CELLS = 25_000_000
#: Weight of the distance from the diagonal (in progress, times the largest magnitude) added
#: to the local cost: it decides only between paths that match the forces equally well.
TIE_BREAK = 1e-3


def _dtw_module() -> Any:
    """Return dtw-python's module, or raise an ImportError naming the extra."""
    try:
        import dtw
    except ModuleNotFoundError as exc:
        raise ImportError(
            "dynamic time warping needs the optional extra 'dtw' (dtw-python): "
            'pip install "asm[dtw]"'
        ) from exc
    if not (hasattr(dtw, "dtw") and hasattr(dtw, "StepPattern")):  # the PyPI package "dtw"
        raise ImportError(
            f"dynamic time warping needs dtw-python (the extra 'dtw'); the module 'dtw' at "
            f"{getattr(dtw, '__file__', '?')} is another package: pip install dtw-python"
        )
    return dtw


def _window(window: Any) -> float | None:
    if window is None:
        return None
    if isinstance(window, bool) or not isinstance(window, numbers.Real) or not 0 < window <= 1:
        raise ValueError(f"window: expected a band half-width in (0, 1] of s, got {window!r}")
    return float(window)


def dtw_path(
    s: ArrayLike,
    force: ArrayLike,
    s_ref: ArrayLike,
    force_ref: ArrayLike,
    window: Any = None,
    derivative: bool = True,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Align two force magnitudes by DTW: the path as pairs of progress ``(s[i], s_ref[j])``.

    Not public (its caller is :func:`dtw_warp`); the arguments are those of
    :func:`dtw_warp`.
    """
    sv = progress_array(np.asarray(s, dtype=np.float64))
    sr = progress_array(np.asarray(s_ref, dtype=np.float64))
    for name, v in (("s", sv), ("s_ref", sr)):
        if v.ndim != 1 or v.shape[0] < 3 or np.any(np.diff(v) <= 0):
            raise ValueError(f"{name}: expected strictly increasing progress of at least 3 samples")
    m = _magnitude(force, sv.shape[0])
    try:
        mr = _magnitude(force_ref, sr.shape[0])
    except ValueError as exc:
        raise ValueError(f"force_ref{str(exc).removeprefix('force')}") from None
    w = _window(window)
    if not isinstance(derivative, bool | np.bool_):
        raise ValueError(f"derivative: expected True or False, got {derivative!r}")
    dtw = _dtw_module()
    if sv.shape[0] * sr.shape[0] > MAX_CELLS:  # resample both onto a coarser, uniform grid
        n = math.isqrt(MAX_CELLS)
        grid = np.linspace(0.0, 1.0, n)
        m, mr = np.interp(grid, sv, m), np.interp(grid, sr, mr)
        sv = sr = grid
    if derivative:  # Keogh and Pazzani's derivative DTW, the slope per unit of progress
        m, mr = np.gradient(m, sv), np.gradient(mr, sr)
    kw: dict[str, Any] = {"step_pattern": "symmetric2"}
    if w is not None:
        size = max(1, math.ceil(w * max(sv.shape[0], sr.shape[0])))
        kw |= {"window_type": "slantedband", "window_args": {"window_size": size}}
    # the local cost |m_i - m_r,j|, plus a tie-break towards the diagonal: where both forces
    # are flat every path costs the same, and dtw-python's first choice runs far off it
    scale = max(float(np.abs(m).max()), float(np.abs(mr).max()), np.finfo(float).tiny)
    cost = np.abs(m[:, None] - mr[None, :]) + TIE_BREAK * scale * np.abs(sv[:, None] - sr)
    try:
        al = dtw.dtw(cost, **kw)
    except ValueError as exc:  # "No warping path found compatible with the local constraints"
        raise ValueError(f"window: {window!r} admits no alignment ({exc})") from None
    return sv[al.index1], sr[al.index2]


def _mean_over(keys: NDArray, values: NDArray, at: NDArray) -> NDArray[np.float64]:
    """Mean of ``values`` over the path pairs of each distinct key, interpolated at ``at``."""
    uniq, inv = np.unique(keys, return_inverse=True)
    mean = np.bincount(inv, weights=values) / np.bincount(inv)
    return np.interp(at, uniq, mean)


def dtw_warp(
    s: ArrayLike,
    force: ArrayLike,
    s_ref: ArrayLike,
    force_ref: ArrayLike,
    *,
    window: float | None = None,
    derivative: bool = True,
) -> NDArray[np.float64]:
    """Monotone warp of a recording's progress onto a reference's, by DTW of force magnitudes.

    ``u = w(s)``: the reference progress that dynamic time warping matches to each sample of
    the recording (the mean over the alignment's pairs that hold the sample; see the module
    notes). By default the slopes of the magnitudes are aligned, not their values
    (derivative DTW). Needs the optional extra ``dtw`` (dtw-python).

    Parameters
    ----------
    s : array-like of shape (T,)
        Progress of the recording, strictly increasing, in ``[0, 1]``.
    force : array-like of shape (T,) or (T, k)
        Its force (N): the magnitude (absolute value, or norm of each row) is aligned.
    s_ref : array-like of shape (T_ref,)
        Progress of the reference recording.
    force_ref : array-like of shape (T_ref,) or (T_ref, k)
        Its force (N).
    window : float, optional
        Half-width of a Sakoe-Chiba band around the diagonal, as a fraction of progress in
        ``(0, 1]``: no sample is matched further than that from its own phase. ``None``: no
        band.
    derivative : bool, default=True
        Align the magnitudes' slopes ``dm/ds`` (N per unit progress; derivative DTW), which
        a force level that differs between recordings (friction that grows with depth) does
        not shift; ``False`` aligns the magnitudes themselves (N).

    Returns
    -------
    ndarray of shape (T,)
        Reference progress ``u`` of each sample, non-decreasing, in ``[0, 1]``.

    Raises
    ------
    ImportError
        If dtw-python (the extra ``dtw``) is not installed.
    ValueError
        Naming the argument: progress outside ``[0, 1]`` or not increasing, a force of the
        wrong shape or not finite, a ``window`` out of range or too narrow for any path.

    Examples
    --------
    A force rise that comes 0.05 later than the reference's (10 samples of 0.005) is mapped
    back onto it:

    >>> import numpy as np
    >>> s = np.linspace(0.0, 1.0, 201)
    >>> ref = 3.0 / (1.0 + np.exp(-(s - 0.50) / 0.02))  # N
    >>> late = 3.0 / (1.0 + np.exp(-(s - 0.55) / 0.02))
    >>> u = dtw_warp(s, late, s, ref)
    >>> float(np.interp(0.55, s, u).round(3))  # the late rise's midpoint, on the reference
    0.5
    """
    a, b = dtw_path(s, force, s_ref, force_ref, window, derivative)
    sv = np.asarray(s, dtype=np.float64)
    return _mean_over(a, b, sv) if a.shape[0] else sv.copy()


def reference_landmarks(s_ref: ArrayLike, force_ref: ArrayLike, k: int) -> NDArray[np.float64]:
    """Return the phases of the ``k`` steepest rises or falls of the reference's magnitude.

    Not public: the landmarks of ``RegisteredRegressor(event="dtw")``, the ``k`` highest
    peaks of ``|dm/ds|`` at least 0.05 of progress apart, in phase order (fewer when the
    magnitude has fewer; none at the first or last sample).
    """
    from scipy.signal import find_peaks

    sr = progress_array(np.asarray(s_ref, dtype=np.float64))
    slope = np.abs(np.gradient(_magnitude(force_ref, sr.shape[0]), sr))
    gap = max(1, int(0.05 * (sr.shape[0] - 1) / max(float(sr[-1] - sr[0]), 1e-12)))
    peaks, _ = find_peaks(np.r_[0.0, slope[1:-1], 0.0], distance=gap, height=1e-12)
    top = peaks[np.argsort(slope[peaks], kind="stable")[::-1][:k]]
    return np.sort(sr[top])


def dtw_phases(
    s: ArrayLike,
    force: ArrayLike,
    s_ref: ArrayLike,
    force_ref: ArrayLike,
    targets: ArrayLike,
    window: Any = None,
    derivative: bool = True,
) -> NDArray[np.float64]:
    """Return the phases DTW matches to the reference phases ``targets`` (the inverse warp).

    Not public: where ``RegisteredRegressor(event="dtw")`` places the reference's landmarks.
    """
    a, b = dtw_path(s, force, s_ref, force_ref, window, derivative)
    return _mean_over(b, a, np.asarray(targets, dtype=np.float64))


def dtw_register(
    progress: list[ArrayLike],
    forces: list[ArrayLike],
    reference: int = 0,
    *,
    window: float | None = None,
    derivative: bool = True,
) -> list[NDArray[np.float64]]:
    """Register recordings on one of them by DTW: each one's progress warped onto the reference.

    The counterpart of :func:`asm.registration.landmark_register` without events: the
    registered progress of recording ``i`` is :func:`dtw_warp` of its force magnitude onto
    that of recording ``reference`` (whose own progress is kept). Needs the extra ``dtw``.

    Parameters
    ----------
    progress : list of array-like of shape (T_i,)
        Progress of each recording.
    forces : list of array-like of shape (T_i,) or (T_i, k)
        Force of each recording (N).
    reference : int, default=0
        Index of the reference recording.
    window : float, optional
        Sakoe-Chiba band of :func:`dtw_warp`.
    derivative : bool, default=True
        Align the slopes of the magnitudes (:func:`dtw_warp`).

    Returns
    -------
    list of ndarray of shape (T_i,)
        Registered progress of each recording.

    Examples
    --------
    Three recordings of one rise at 0.45, 0.50 and 0.55, registered on the middle one:

    >>> import numpy as np
    >>> s = np.linspace(0.0, 1.0, 201)
    >>> forces = [3.0 / (1.0 + np.exp(-(s - e) / 0.02)) for e in (0.45, 0.50, 0.55)]
    >>> u = dtw_register([s, s, s], forces, reference=1)
    >>> [float(np.interp(e, s, ui).round(3)) for e, ui in zip((0.45, 0.5, 0.55), u)]
    [0.5, 0.5, 0.5]
    """
    if len(forces) != len(progress):
        raise ValueError(
            f"forces: expected {len(progress)} recordings to match progress, got {len(forces)}"
        )
    if isinstance(reference, bool) or not isinstance(reference, numbers.Integral):
        raise ValueError(f"reference: expected the index of a recording, got {reference!r}")
    if not 0 <= reference < len(progress):
        raise ValueError(f"reference: expected an index in [0, {len(progress)}), got {reference}")
    r = int(reference)
    return [
        np.asarray(progress_array(np.asarray(p, dtype=np.float64)), dtype=np.float64).copy()
        if i == r
        else dtw_warp(p, f, progress[r], forces[r], window=window, derivative=derivative)
        for i, (p, f) in enumerate(zip(progress, forces, strict=True))
    ]
