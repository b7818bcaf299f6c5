"""Synthetic libraries whose true model is known: for tests, notebooks and benchmarks.

- :func:`insertion_like_wrench`: a smooth, known wrench of a peg insertion as a function of
  the hole depth ``h`` (m) and the progress ``s`` (the approach is discarded, as in
  Kramberger et al. 2016: ``s = 0`` at first contact, ``s = 1`` at the bottom).
- :func:`make_insertion_like_library`: the estimator table (:mod:`asm.table`) sampled from it
  at given depths (default: the library depths of Kramberger et al. 2016, §IV,
  16 + [0, -2, ..., -12] cm).
- :func:`insertion_pose`, :func:`make_insertion_trajectories`: Cartesian insertion motions
  whose shape depends linearly on the depth, for movement generalization.
- :func:`make_insertion_like_demonstrations`: both as a :class:`asm.data.DemonstrationLibrary`.

The model (units: N, N m, m). With the inserted length ``z(s) = h m(s)``, ``m`` the
minimum-jerk profile ``10 s^3 - 15 s^4 + 6 s^5``:

- ``Fz = -(2 + 150 z) - 6 exp(-((s - 0.08) / 0.04)^2)`` (friction growing with the inserted
  length, a chamfer bump at entry);
- ``Fx = 1.5 sin(2 pi z / 0.25) (1 - 0.5 s)``, ``Fy = 0.8 cos(2 pi z / 0.3) s`` (lateral
  contact forces that drift with the inserted length);
- ``Mx = -0.1 Fy``, ``My = 0.1 Fx`` (10 cm lever), ``Mz = 0.3 z s``.

Each wrench component is smooth in ``h`` and ``s``; ``Fz`` and ``Mz`` are linear in ``h``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm._checks import check_int, check_scalar
from asm.model_selection import PAPER_LIBRARY_DEPTHS
from asm.table import stack_table

__all__ = [
    "insertion_like_wrench",
    "insertion_pose",
    "make_insertion_like_demonstrations",
    "make_insertion_like_library",
    "make_insertion_trajectories",
    "minimum_jerk",
]


def minimum_jerk(s: ArrayLike) -> NDArray[np.float64]:
    """Minimum-jerk profile ``10 s^3 - 15 s^4 + 6 s^5`` (0 at s=0, 1 at s=1).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.synthetic import minimum_jerk
    >>> print(np.round(minimum_jerk([0.0, 0.25, 0.5, 1.0]), 4))
    [0.     0.1035 0.5    1.    ]
    """
    s = np.asarray(s, dtype=np.float64)
    return s**3 * (10.0 + s * (-15.0 + 6.0 * s))


def insertion_like_wrench(depth: float, s: ArrayLike) -> NDArray[np.float64]:
    """Evaluate the true wrench ``[Fx, Fy, Fz, Mx, My, Mz]`` at depth ``depth`` (m), progress ``s``.

    Parameters
    ----------
    depth : float
        Hole depth in metres.
    s : array-like of shape (T,)
        Progress in ``[0, 1]``.

    Returns
    -------
    ndarray of shape (T, 6)
        Forces in N, torques in N m (see the module docstring for the formulas).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.synthetic import insertion_like_wrench
    >>> w = insertion_like_wrench(0.1, [0.0, 0.5, 1.0])
    >>> print(w.shape, np.round(w[:, 2], 2))
    (3, 6) [ -2.11  -9.5  -17.  ]
    """
    s = np.asarray(s, dtype=np.float64).reshape(-1)
    z = depth * minimum_jerk(s)
    fz = -(2.0 + 150.0 * z) - 6.0 * np.exp(-(((s - 0.08) / 0.04) ** 2))
    fx = 1.5 * np.sin(2.0 * np.pi * z / 0.25) * (1.0 - 0.5 * s)
    fy = 0.8 * np.cos(2.0 * np.pi * z / 0.3) * s
    return np.column_stack([fx, fy, fz, -0.1 * fy, 0.1 * fx, 0.3 * z * s])


#: Bounds of the generators' arguments: depths in [0, MAX_DEPTH] m, at most MAX_SAMPLES
#: samples per recording, noise at most MAX_NOISE (N, N m).
MAX_DEPTH, MAX_SAMPLES, MAX_NOISE = 1.0, 10**6, 1e6


def _checked(
    depths: Any, n_samples: Any, noise: Any, random_state: Any
) -> tuple[NDArray[np.float64], int, float, np.random.Generator]:
    """Check the generators' common arguments; return them converted, with the generator."""
    if depths is None:
        d = np.asarray(PAPER_LIBRARY_DEPTHS, dtype=np.float64)
    else:
        what = f"depths: expected one or more depths in [0, {MAX_DEPTH:g}] m, got {depths!r}"
        if isinstance(depths, str | bytes):
            raise TypeError(what)
        try:
            d = np.asarray(depths, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError, OverflowError) as exc:
            raise TypeError(what) from exc
        if d.size == 0 or not np.all((d >= 0.0) & (d <= MAX_DEPTH)):  # also NaN
            raise ValueError(what)
    n = check_int(n_samples, "n_samples", low=2, high=MAX_SAMPLES)
    sigma = check_scalar(noise, "noise", high=MAX_NOISE, low_open=False, unit="N")
    try:
        rng = np.random.default_rng(random_state)
    except (TypeError, ValueError) as exc:
        raise TypeError(
            f"random_state: expected None, a non-negative int or a numpy Generator, "
            f"got {random_state!r}"
        ) from exc
    return d, n, sigma, rng


def make_insertion_like_library(
    depths: ArrayLike | None = None,
    *,
    n_samples: int = 200,
    length_jitter: int = 0,
    noise: float = 0.0,
    random_state: int | np.random.Generator | None = None,
    wrench: Any = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Estimator table sampled from a known wrench model at several depths.

    Parameters
    ----------
    depths : array-like of shape (n_recordings,), optional
        Hole depths in metres; default :data:`asm.model_selection.PAPER_LIBRARY_DEPTHS`.
    n_samples : int, default=200
        Samples per recording, uniform in ``s`` over ``[0, 1]``.
    length_jitter : int, default=0
        Each recording gets ``n_samples + k`` samples with ``k`` drawn uniformly from
        ``[-length_jitter, length_jitter]`` (recordings of different lengths).
    noise : float, default=0.0
        Standard deviation of white Gaussian noise added to every channel (N, N m).
    random_state : int or numpy Generator, optional
        Seed for the noise and the jitter.
    wrench : callable, optional
        ``wrench(depth, s) -> (T, n_channels)``; default :func:`insertion_like_wrench`.

    Returns
    -------
    X : ndarray of shape (n_total, 2)
        ``[depth, s]`` rows, recordings contiguous.
    y : ndarray of shape (n_total, n_channels)
        The wrench (noisy when ``noise > 0``).
    groups : ndarray of shape (n_total,)
        The depth of each row (for ``LeaveOneGroupOut``).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.synthetic import make_insertion_like_library
    >>> X, y, depth = make_insertion_like_library(n_samples=50, random_state=0)
    >>> print(X.shape, y.shape, np.unique(depth).size)
    (350, 2) (350, 6) 7
    """
    depths, n_samples, noise, rng = _checked(depths, n_samples, noise, random_state)
    length_jitter = check_int(length_jitter, "length_jitter", low=0, high=n_samples - 2)
    if wrench is not None and not callable(wrench):
        raise TypeError(f"wrench: expected a callable wrench(depth, s) or None, got {wrench!r}")
    f = insertion_like_wrench if wrench is None else wrench
    P, S, Y = [], [], []
    for h in depths:
        k = int(rng.integers(-length_jitter, length_jitter + 1)) if length_jitter else 0
        s = np.linspace(0.0, 1.0, int(n_samples) + k)
        yi = np.asarray(f(float(h), s), dtype=np.float64)
        if noise > 0:
            yi = yi + noise * rng.standard_normal(yi.shape)
        P.append([float(h)])
        S.append(s)
        Y.append(yi)
    X, y = stack_table(P, S, Y)
    return X, y, X[:, 0].copy()


def insertion_pose(depth: float, s: ArrayLike) -> NDArray[np.float64]:
    """Evaluate the true pose of the synthetic insertion at depth ``depth`` (m), progress ``s``.

    The tool starts at ``(0.5, 0.0, 0.3)`` m at contact and moves down by ``depth`` along a
    minimum-jerk profile, drifting sideways by ``0.2 depth sin(pi s)`` in ``x`` and
    ``0.1 depth m(s)`` in ``y``, while turning about the vertical axis by
    ``2 depth m(s)`` rad (a slight screwing motion) from a tool pointing down.

    Returns
    -------
    ndarray of shape (T, 7)
        ``[x, y, z, qw, qx, qy, qz]`` (m; unit quaternion).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.synthetic import insertion_pose
    >>> pose = insertion_pose(0.1, [0.0, 1.0])
    >>> print(pose.shape, np.round(pose[:, 2], 3))
    (2, 7) [0.3 0.2]
    """
    s = np.asarray(s, dtype=np.float64).reshape(-1)
    m = minimum_jerk(s)
    pos = np.column_stack([0.5 + 0.2 * depth * np.sin(np.pi * s), 0.1 * depth * m, 0.3 - depth * m])
    # tool pointing down: 180 deg about x, then a turn of angle a about the world z axis
    a = 2.0 * depth * m
    qz = np.column_stack([np.cos(a / 2), np.zeros_like(a), np.zeros_like(a), np.sin(a / 2)])
    qx = np.array([0.0, 1.0, 0.0, 0.0])
    # q = qz * qx (Hamilton product, w first)
    w = -qz[:, 1:] @ qx[1:] + qz[:, 0] * qx[0]
    v = qz[:, 0:1] * qx[1:] + qx[0] * qz[:, 1:] + np.cross(qz[:, 1:], qx[1:])
    return np.column_stack([pos, w, v])


def make_insertion_trajectories(
    depths: ArrayLike | None = None,
    *,
    n_samples: int = 200,
    duration: Any = None,
) -> list[tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """Time-stamped Cartesian insertion motions at several depths.

    Parameters
    ----------
    depths : array-like, optional
        Depths in metres (default: the paper's library depths).
    n_samples : int, default=200
        Samples per motion.
    duration : callable or float, optional
        Duration in seconds, or ``duration(depth)``; default ``2 + 10 depth`` s (deeper holes
        take longer, linearly).

    Returns
    -------
    list of (t, pose)
        ``t`` of shape (T,) in s from 0; ``pose`` of shape (T, 7) from :func:`insertion_pose`.

    Examples
    --------
    >>> from asm.synthetic import make_insertion_trajectories
    >>> (t, pose), = make_insertion_trajectories([0.1], n_samples=50)
    >>> print(t.shape, pose.shape)
    (50,) (50, 7)
    """
    depths = PAPER_LIBRARY_DEPTHS if depths is None else np.asarray(depths, float).reshape(-1)
    out = []
    for h in depths:
        tau = (
            (2.0 + 10.0 * h)
            if duration is None
            else (float(duration(h)) if callable(duration) else float(duration))
        )
        s = np.linspace(0.0, 1.0, int(n_samples))
        out.append((s * tau, insertion_pose(float(h), s)))
    return out


def make_insertion_like_demonstrations(
    depths: ArrayLike | None = None,
    *,
    n_samples: int = 200,
    noise: float = 0.0,
    random_state: int | np.random.Generator | None = None,
) -> Any:
    """Cartesian demonstrations (pose and wrench) at several depths, as a library.

    Returns
    -------
    asm.data.DemonstrationLibrary
        One recording per depth with ``params={"depth": h}`` (m), the pose of
        :func:`insertion_pose` over the duration ``2 + 10 h`` s and the wrench of
        :func:`insertion_like_wrench` (plus optional white noise, N and N m).

    Examples
    --------
    >>> from asm.synthetic import make_insertion_like_demonstrations
    >>> library = make_insertion_like_demonstrations([0.04, 0.08], n_samples=50)
    >>> print(len(library), library.param_names)
    2 ('depth',)
    """
    from asm.data import Demonstration, DemonstrationLibrary

    depths, n_samples, noise, rng = _checked(depths, n_samples, noise, random_state)
    demos = []
    for (t, pose), h in zip(
        make_insertion_trajectories(depths, n_samples=n_samples), depths, strict=True
    ):
        w = insertion_like_wrench(float(h), t / t[-1])
        if noise > 0:
            w = w + noise * rng.standard_normal(w.shape)
        demos.append(
            Demonstration(
                t,
                pose,
                w,
                kind="cartesian",
                params={"depth": float(h)},
                param_units={"depth": "m"},
            )
        )
    return DemonstrationLibrary(demos)
