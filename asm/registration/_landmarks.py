r"""The landmark warp: a monotone piecewise-linear warp of progress through event phases.

Landmark registration (Ramsay and Silverman, *Functional Data Analysis*, 2nd ed., Springer
2005, ch. 7 "Registration", §7.3): each recording ``i`` gets a monotone warp ``u = w_i(s)``
that maps its event phases ``e_i1 < ... < e_iK`` onto target phases ``m_1 < ... < m_K``
(by default their mean over the library, the structural mean), with ``w_i(0) = 0`` and
``w_i(1) = 1``; here the warp is piecewise linear through the knots
``(0, 0), (e_ik, m_k), (1, 1)``. The registered recordings share their events at ``u = m_k``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm._profile_base import progress_array

__all__ = ["landmark_register", "landmark_warp"]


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

    Examples
    --------
    A recording that lands at ``s = 0.8`` registered onto a landing at ``u = 0.9``: the
    approach is stretched by 0.9 / 0.8, the press after the landing compressed by 0.1 / 0.2.

    >>> import numpy as np
    >>> landmark_warp([0.0, 0.4, 0.8, 0.9, 1.0], [0.8], [0.9]).round(3)
    array([0.  , 0.45, 0.9 , 0.95, 1.  ])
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

    Examples
    --------
    Two recordings landing at ``s = 0.8`` and ``0.9`` both land at their mean, ``u = 0.85``:

    >>> import numpy as np
    >>> s = np.linspace(0.0, 1.0, 11)
    >>> u, targets = landmark_register([s, s], [[0.8], [0.9]])
    >>> targets
    array([0.85])
    >>> round(float(u[0][8]), 12), round(float(u[1][9]), 12)  # at each one's landing
    (0.85, 0.85)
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


def _knots(a: ArrayLike, name: str) -> NDArray[np.float64]:
    v = np.asarray(a, dtype=np.float64).reshape(-1)
    if not (np.all((v > 0) & (v < 1)) and np.all(np.diff(v) > 0)):
        raise ValueError(f"{name}: expected strictly increasing phases in (0, 1), got {v}")
    return v
