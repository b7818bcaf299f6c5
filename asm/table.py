"""The estimator table: how recordings are laid out for the sensory models.

Every sensory model in :mod:`asm` is a scikit-learn regressor over one table:

- ``X`` has shape ``(n_samples, n_params + 1)``: the task parameters first (zero or more
  columns, e.g. the hole depth in metres), then, last, the movement's progress
  ``s = t / tau`` in ``[0, 1]``.
- ``y`` has shape ``(n_samples, n_channels)``: the sensor channels, usually the wrench
  ``(Fx, Fy, Fz, Mx, My, Mz)`` in newtons and newton-metres.

Rows of one recording are contiguous and in time order. A new recording starts wherever the
task parameters change or the progress goes back (``s[i] < s[i - 1]``). Several recordings at
the same parameters therefore stay separate sequences, and ``groups=X[:, 0]`` (the depth) makes
``LeaveOneGroupOut`` hold out whole conditions.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "check_progress",
    "check_table",
    "real_array",
    "recording_bounds",
    "split_table",
    "stack_table",
]


def check_table(
    X: ArrayLike,
    y: ArrayLike | None = None,
    *,
    n_features: int | None = None,
    min_features: int = 1,
    check_s: bool = True,
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """Validate an estimator table and return it as float64 arrays.

    Parameters
    ----------
    X : array-like of shape (n_samples, n_params + 1)
        Task parameters, then progress ``s`` in ``[0, 1]`` as the last column.
    y : array-like of shape (n_samples, n_channels) or (n_samples,), optional
        Sensor channels. A 1-D ``y`` is returned as a single column.
    n_features : int, optional
        Required number of columns of ``X`` (e.g. the number seen in ``fit``).
    min_features : int, default=1
        Smallest admissible number of columns of ``X``.
    check_s : bool, default=True
        Require the last column to lie in ``[0, 1]``.

    Returns
    -------
    X : ndarray of shape (n_samples, n_features)
    y : ndarray of shape (n_samples, n_channels) or None

    Raises
    ------
    ValueError
        If an argument is empty, has the wrong shape, holds NaN or inf, or ``s`` leaves
        ``[0, 1]``. The message names the argument.

    Examples
    --------
    >>> from asm.table import check_table
    >>> X, y = check_table([[0.1, 0.0], [0.1, 1.0]], [[1.0] * 6, [2.0] * 6])
    >>> print(X.dtype, X.shape, y.shape)
    float64 (2, 2) (2, 6)
    """
    X = _as_float_2d(X, "X")
    if X.shape[1] < min_features:
        raise ValueError(
            f"X: expected at least {min_features} column(s) (task parameters, then progress s "
            f"last), got {X.shape[1]}"
        )
    if n_features is not None and X.shape[1] != n_features:
        raise ValueError(
            f"X: expected {n_features} column(s) as seen in fit (task parameters, then progress "
            f"s), got {X.shape[1]}"
        )
    if check_s:
        check_progress(X[:, -1], name="X[:, -1] (progress s)")
    if y is None:
        return X, None
    y_arr = np.asarray(y)
    if y_arr.ndim == 1:
        y_arr = y_arr[:, None]
    y_arr = _as_float_2d(y_arr, "y")
    if y_arr.shape[0] != X.shape[0]:
        raise ValueError(f"y: expected {X.shape[0]} rows to match X, got {y_arr.shape[0]}")
    return X, y_arr


def check_progress(s: ArrayLike, *, name: str = "s") -> NDArray[np.float64]:
    """Check that progress values are finite and inside ``[0, 1]``.

    Parameters
    ----------
    s : array-like
        Progress values ``t / tau`` (dimensionless).
    name : str
        Name used in the error message.

    Returns
    -------
    ndarray
        ``s`` as float64.

    Examples
    --------
    >>> from asm.table import check_progress
    >>> check_progress([0.0, 0.5, 1.0])
    array([0. , 0.5, 1. ])
    >>> check_progress([1.5])
    Traceback (most recent call last):
        ...
    ValueError: s: progress must lie in [0, 1], got values in ...
    """
    s = np.asarray(s, dtype=np.float64)
    if not np.all(np.isfinite(s)):
        raise ValueError(f"{name}: expected finite values, got NaN or inf")
    if s.size and (s.min() < 0.0 or s.max() > 1.0):
        raise ValueError(
            f"{name}: progress must lie in [0, 1], got values in [{s.min():.6g}, {s.max():.6g}]"
        )
    return s


def split_table(X: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Split a validated table into task parameters ``(n, n_params)`` and progress ``(n,)``.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.table import split_table
    >>> params, s = split_table(np.array([[0.1, 0.0], [0.1, 1.0]]))
    >>> print(params.shape, s)
    (2, 1) [0. 1.]
    """
    return X[:, :-1], X[:, -1]


def recording_bounds(X: NDArray[np.float64], *, min_length: int = 2) -> list[tuple[int, int]]:
    """Row ranges ``[start, stop)`` of the recordings in a table.

    A new recording starts where the task parameters change or the progress goes back.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_params + 1)
        A validated table.
    min_length : int, default=2
        Fewest rows a recording may have. A shorter one means the progress went backwards
        inside what must be one recording, and raises.

    Returns
    -------
    list of (int, int)
        Half-open row ranges, in table order.

    Raises
    ------
    ValueError
        If a recording is shorter than ``min_length`` rows.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.table import recording_bounds
    >>> X = np.array([[0.1, 0.0], [0.1, 1.0], [0.2, 0.0], [0.2, 1.0]])
    >>> recording_bounds(X)
    [(0, 2), (2, 4)]
    """
    n = X.shape[0]
    if n == 0:
        return []
    params, s = split_table(X)
    new = np.zeros(n, dtype=bool)
    new[0] = True
    if n > 1:
        new[1:] = s[1:] < s[:-1]
        if params.shape[1]:
            new[1:] |= np.any(params[1:] != params[:-1], axis=1)
    starts = np.flatnonzero(new)
    stops = np.append(starts[1:], n)
    bounds = [(int(a), int(b)) for a, b in zip(starts, stops, strict=True)]
    for a, b in bounds:
        if b - a < min_length:
            raise ValueError(
                f"X: the recording starting at row {a} has {b - a} row(s), fewer than "
                f"{min_length}; progress s went backwards (or the task parameters changed) "
                f"inside what must be one recording"
            )
    return bounds


def stack_table(
    params: list[ArrayLike], s: list[ArrayLike], y: list[ArrayLike]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Build ``(X, y)`` from per-recording task parameters, progress and channels.

    Parameters
    ----------
    params : list of array-like of shape (n_params,)
        Task parameters of each recording.
    s : list of array-like of shape (T_i,)
        Progress of each recording, in ``[0, 1]``.
    y : list of array-like of shape (T_i, n_channels)
        Channels of each recording.

    Returns
    -------
    X : ndarray of shape (sum T_i, n_params + 1)
    y : ndarray of shape (sum T_i, n_channels)

    Examples
    --------
    >>> import numpy as np
    >>> from asm.table import stack_table
    >>> z = np.zeros((2, 6))
    >>> X, y = stack_table([[0.1], [0.2]], [[0.0, 1.0]] * 2, [z, z + 1])
    >>> print(X)
    [[0.1 0. ]
     [0.1 1. ]
     [0.2 0. ]
     [0.2 1. ]]
    """
    if not (len(params) == len(s) == len(y)):
        raise ValueError("params, s, y: expected lists of equal length")
    Xs, ys = [], []
    for p, si, yi in zip(params, s, y, strict=True):
        p = np.atleast_1d(np.asarray(p, dtype=np.float64))
        si = np.asarray(si, dtype=np.float64).ravel()
        yi = np.asarray(yi, dtype=np.float64)
        if yi.ndim == 1:
            yi = yi[:, None]
        if yi.shape[0] != si.shape[0]:
            raise ValueError(f"y: expected {si.shape[0]} rows to match s, got {yi.shape[0]}")
        Xs.append(np.column_stack([np.tile(p, (si.shape[0], 1)), si]))
        ys.append(yi)
    return np.vstack(Xs), np.vstack(ys)


def real_array(a: ArrayLike, name: str) -> NDArray:
    """Return ``a`` as an array of real numbers (bool, int or float), else raise ``ValueError``.

    Parameters
    ----------
    a : array-like
        The input.
    name : str
        The argument's name, for the message.

    Returns
    -------
    ndarray
        ``numpy.asarray(a)`` (not converted, not copied).

    Examples
    --------
    >>> from asm.table import real_array
    >>> real_array([1, 2], "a")
    array([1, 2])
    >>> real_array(["x"], "a")
    Traceback (most recent call last):
        ...
    ValueError: a: expected a numeric array, got dtype <U1
    """
    arr = np.asarray(a)
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.number) or arr.dtype == bool):
        raise ValueError(f"{name}: expected a numeric array, got dtype {arr.dtype}")
    if np.iscomplexobj(arr):
        raise ValueError(f"{name}: expected real numbers, got complex dtype {arr.dtype}")
    return arr


def _as_float_2d(a: ArrayLike, name: str) -> NDArray[np.float64]:
    arr = real_array(a, name).astype(np.float64, copy=False)
    if arr.ndim != 2:
        raise ValueError(f"{name}: expected a 2-D array, got shape {arr.shape}")
    if arr.shape[0] == 0:
        raise ValueError(f"{name}: expected at least one sample (row), got 0")
    if arr.shape[1] == 0:
        raise ValueError(f"{name}: expected at least one column, got 0")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: expected finite values, got NaN or inf")
    return arr
