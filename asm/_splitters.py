"""Splitters that keep recordings whole (re-exported by :mod:`asm.model_selection`).

Group labels of a table's rows by task condition (:func:`condition_groups`) or by recording
(:func:`recording_groups`); the splitters :class:`LeaveOneConditionOut` and
:class:`HeldOutConditions` (the split of Kramberger et al. 2016, §IV);
:func:`split_cuts_recordings`, which checks any splitter against a table; and
:func:`cut_recordings` / :class:`RecordingSplitWarning`, the check every sensory model makes
of its training table. Why these and not scikit-learn's ``KFold``: see the notes of
:mod:`asm.model_selection`.

How a cut recording is recognised
---------------------------------
A sensory model sees only its training rows, not the splitter, so ``cross_val_score(model,
X, y, cv=5)`` (an unshuffled ``KFold``) or ``cv=KFold(5, shuffle=True)`` cannot be refused
up front. What they leave behind can be recognised: every model's ``fit`` runs
:func:`warn_cut_recordings`, which judges the recordings of at least
:data:`CUT_CHECK_MIN_SAMPLES` samples whose progress steps lie on a grid (95 % of them
whole multiples of the median step within 1 %: recordings sampled at a fixed rate, as
recorders and :meth:`asm.data.DemonstrationLibrary.to_table` give them; irregularly
sampled recordings are not judged), and flags one

- whose progress has *gaps*: at least :data:`GAP_SHARE` (5 %) of its steps longer than
  :data:`GAP_FACTOR` (1.9) times its median step (rows removed from inside it: a shuffled
  ``KFold``, ``ShuffleSplit``, ``train_test_split``), or
- that starts more than :data:`END_MARGIN` (0.05) later in progress, or ends more than 0.05
  earlier, than the median recording of the table (at least 3 recordings; its beginning or
  end went to the test fold: an unshuffled ``KFold``).

Recordings sampled on one grid (the tables of :meth:`asm.data.DemonstrationLibrary.to_table`,
of :mod:`asm.synthetic`) never trip it; a recording with dropped samples or one that really
stopped early does, and the warning says what it saw.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.model_selection import BaseCrossValidator, LeaveOneGroupOut

from asm._checks import check_scalar
from asm.table import check_table, recording_bounds

__all__ = [
    "CUT_CHECK_MIN_SAMPLES",
    "END_MARGIN",
    "GAP_FACTOR",
    "GAP_SHARE",
    "PAPER_EVALUATION_DEPTHS",
    "PAPER_LIBRARY_DEPTHS",
    "HeldOutConditions",
    "LeaveOneConditionOut",
    "RecordingSplitWarning",
    "condition_groups",
    "cut_recordings",
    "recording_groups",
    "split_cuts_recordings",
    "warn_cut_recordings",
]

#: Library depths of Kramberger et al. 2016 (§IV) in metres: 0.16 + [0, -0.02, ..., -0.12].
PAPER_LIBRARY_DEPTHS: NDArray[np.float64] = np.round(0.16 - 0.02 * np.arange(7), 10)
#: Evaluation depths of Kramberger et al. 2016 (§IV) in metres: 0.16 + [-0.01, -0.03, ..., -0.11].
PAPER_EVALUATION_DEPTHS: NDArray[np.float64] = np.round(0.15 - 0.02 * np.arange(6), 10)

PAPER_LIBRARY_DEPTHS.setflags(write=False)
PAPER_EVALUATION_DEPTHS.setflags(write=False)

#: Fewest samples of a recording that :func:`cut_recordings` judges.
CUT_CHECK_MIN_SAMPLES = 10
#: A progress step longer than this many median steps of its recording is a gap.
GAP_FACTOR = 1.9
#: Share of a recording's steps that must be gaps for it to count as thinned out.
GAP_SHARE = 0.05
#: Progress missing at a recording's start or end, against the table's median recording.
END_MARGIN = 0.05


class RecordingSplitWarning(UserWarning):
    """A training table's recordings look cut by a splitter that ignores groups.

    Issued by every sensory model's ``fit`` (see :func:`cut_recordings`). The usual cause is
    ``cross_val_score(model, X, y, cv=5)`` or ``KFold(shuffle=True)`` without ``groups=``:
    the model is then scored on rows of recordings it was trained on, which gives an
    optimistic figure (on :func:`asm.synthetic.make_insertion_like_library` with noise
    0.2 N, a shuffled 5-fold RMSE well below the leave-one-depth-out one). Split by
    condition instead (:mod:`asm.model_selection`).

    Examples
    --------
    >>> import warnings
    >>> from sklearn.model_selection import KFold, cross_val_score
    >>> from asm import NearestDemoRegressor
    >>> from asm.model_selection import RecordingSplitWarning
    >>> from asm.synthetic import make_insertion_like_library
    >>> X, y, depth = make_insertion_like_library(n_samples=20)
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     _ = cross_val_score(NearestDemoRegressor(), X, y, cv=KFold(3))
    >>> any(issubclass(w.category, RecordingSplitWarning) for w in caught)
    True
    """


def cut_recordings(X: ArrayLike, bounds: list[tuple[int, int]] | None = None) -> list[int]:
    """Find the recordings of a table that look cut by a splitter (rows removed from them).

    Parameters
    ----------
    X : array-like of shape (n_samples, n_params + 1)
        Estimator table (task parameters, then progress ``s``).
    bounds : list of (int, int), optional
        Its recordings' row ranges (default :func:`asm.table.recording_bounds`).

    Returns
    -------
    list of int
        Indices of the recordings with gaps in their progress or a missing start or end
        (see the module notes for the thresholds).

    Examples
    --------
    >>> import numpy as np
    >>> s = np.linspace(0, 1, 50)
    >>> X = np.column_stack([np.repeat([0.1, 0.2, 0.3], 50), np.tile(s, 3)])
    >>> cut_recordings(X)
    []
    >>> cut_recordings(np.delete(X, np.arange(60, 100, 3), axis=0))  # thinned out
    [1]
    >>> cut_recordings(X[20:])  # its beginning went elsewhere
    [0]
    """
    Xa = np.asarray(X, dtype=np.float64)
    if bounds is None:
        bounds = recording_bounds(Xa)
    s = Xa[:, -1]
    judged = [(i, a, b) for i, (a, b) in enumerate(bounds) if b - a >= CUT_CHECK_MIN_SAMPLES]
    out = set()
    judged = [(i, a, b) for i, a, b in judged if _on_a_grid(s[a:b])]
    for i, a, b in judged:
        ds = np.diff(s[a:b])
        pos = ds[ds > 0]
        if np.count_nonzero(ds > GAP_FACTOR * np.median(pos)) >= max(2, GAP_SHARE * ds.size):
            out.add(i)
    if len(judged) >= 3:
        lo = np.median([s[a] for _, a, _ in judged])
        hi = np.median([s[b - 1] for _, _, b in judged])
        for i, a, b in judged:
            if s[a] > lo + END_MARGIN or s[b - 1] < hi - END_MARGIN:
                out.add(i)
    return sorted(out)


def _on_a_grid(s: NDArray[np.float64]) -> bool:
    """Whether a recording's progress steps are whole multiples of its median step (1 %)."""
    pos = np.diff(s)
    pos = pos[pos > 0]
    if pos.size < CUT_CHECK_MIN_SAMPLES - 1:
        return False
    k = pos / np.median(pos)
    return bool(np.mean(np.abs(k - np.round(k)) <= 0.01) >= 0.95)


def warn_cut_recordings(X: NDArray[np.float64], bounds: list[tuple[int, int]]) -> None:
    """Issue a :class:`RecordingSplitWarning` if :func:`cut_recordings` finds any."""
    cut = cut_recordings(X, bounds)
    if not cut:
        return
    shown = ", ".join(map(str, cut[:6])) + (", ..." if len(cut) > 6 else "")
    warnings.warn(
        f"{len(cut)} of the {len(bounds)} recordings of the training table look cut (rows "
        f"missing inside them or at their start or end: recordings {shown}); a splitter that "
        "ignores groups (cv=5, KFold, ShuffleSplit, train_test_split) has split recordings, "
        "and the score will be optimistic. Pass groups= to a group splitter, e.g. "
        "cv=LeaveOneGroupOut() with groups=asm.model_selection.condition_groups(X), or use "
        "cv=asm.model_selection.LeaveOneConditionOut()",
        RecordingSplitWarning,
        stacklevel=5,  # the caller of fit (through _validate_fit_table and restore_on_error)
    )


def _columns(columns: Any, n_params: int, name: str = "columns") -> list[int]:
    """Return the task-parameter column(s) ``columns`` as a list of ints in ``[0, n_params)``."""
    what = f"{name}: expected task-parameter column(s) in [0, {n_params})"
    if isinstance(columns, bool) or not isinstance(columns, int | np.integer | list | tuple):
        raise TypeError(f"{what} (an int or a list of ints), got {columns!r}")
    cols = [columns] if isinstance(columns, int | np.integer) else list(columns)
    if any(isinstance(c, bool) or not isinstance(c, int | np.integer) for c in cols):
        raise TypeError(f"{what} (an int or a list of ints), got {columns!r}")
    if not cols or any(not (0 <= int(c) < n_params) for c in cols):
        raise ValueError(f"{what}, got {columns!r}")
    return [int(c) for c in cols]


def real_values(values: Any, name: str, n: int | None = None) -> NDArray[np.float64]:
    """Return ``values`` as a flat array of finite floats (``n`` of them if given)."""
    what = "finite real numbers" if n is None else f"{n} finite real numbers (one per row)"
    if isinstance(values, str | bytes) or values is None:
        raise TypeError(f"{name}: expected {what}, got {values!r}")
    try:
        a = np.asarray(values, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError, OverflowError) as exc:
        raise TypeError(f"{name}: expected {what}, got {values!r}") from exc
    if not np.all(np.isfinite(a)) or (n is not None and a.size != n):
        raise ValueError(f"{name}: expected {what}, got {values!r}")
    return a


def condition_groups(X: ArrayLike, columns: int | list[int] = 0) -> NDArray[Any]:
    """Group labels of a table's rows by their task condition (for ``LeaveOneGroupOut``).

    Parameters
    ----------
    X : array-like of shape (n_samples, n_params + 1)
        Estimator table (task parameters, then progress ``s``).
    columns : int or list of int, default=0
        Task-parameter column(s) that define a condition.

    Returns
    -------
    ndarray of shape (n_samples,)
        For one column, that column's values; for several, an integer label per distinct
        combination.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.model_selection import condition_groups
    >>> X = np.array([[0.1, 0.0], [0.1, 1.0], [0.2, 0.0], [0.2, 1.0]])
    >>> condition_groups(X)
    array([0.1, 0.1, 0.2, 0.2])
    """
    Xa, _ = check_table(X, min_features=2)
    cols = _columns(columns, Xa.shape[1] - 1)
    if len(cols) == 1:
        return Xa[:, cols[0]].copy()
    _, labels = np.unique(Xa[:, cols], axis=0, return_inverse=True)
    return labels.reshape(-1)


def recording_groups(X: ArrayLike) -> NDArray[np.intp]:
    """One integer label per recording of a table (for group splitters).

    A recording starts where the task parameters change or the progress goes back
    (:func:`asm.table.recording_bounds`), so several recordings at one condition get
    different labels.

    Parameters
    ----------
    X : array-like of shape (n_samples, n_params + 1)
        Estimator table (task parameters, then progress ``s``).

    Returns
    -------
    ndarray of int of shape (n_samples,)
        ``0, 0, ..., 1, 1, ...``: the recording index of each row, in table order.

    Examples
    --------
    >>> recording_groups([[0.1, 0.0], [0.1, 1.0], [0.1, 0.0], [0.1, 1.0], [0.2, 0.0],
    ...                   [0.2, 1.0]]).tolist()
    [0, 0, 1, 1, 2, 2]
    """
    Xa, _ = check_table(X)
    labels = np.empty(Xa.shape[0], dtype=np.intp)
    for i, (a, b) in enumerate(recording_bounds(Xa)):
        labels[a:b] = i
    return labels


def split_cuts_recordings(
    cv: Any, X: ArrayLike, y: Any = None, groups: ArrayLike | None = None
) -> list[tuple[int, int]]:
    """Find the recordings a splitter cuts (part in training, part in test, or partly unused).

    Parameters
    ----------
    cv : splitter
        Any scikit-learn splitter (``split(X, y, groups)``).
    X : array-like of shape (n_samples, n_params + 1)
        Estimator table.
    y, groups : optional
        Passed to ``cv.split``.

    Returns
    -------
    list of (int, int)
        ``(split index, recording index)`` for every recording whose rows the split does not
        keep together (empty: the splitter is safe for this table).

    Examples
    --------
    >>> from sklearn.model_selection import KFold
    >>> X = [[0.1, 0.0], [0.1, 0.5], [0.1, 1.0], [0.2, 0.0], [0.2, 0.5], [0.2, 1.0]]
    >>> split_cuts_recordings(KFold(2), X)
    []
    >>> split_cuts_recordings(KFold(3), X)
    [(0, 0), (1, 0), (1, 1), (2, 1)]
    >>> split_cuts_recordings(LeaveOneConditionOut(), X)
    []
    """
    rec = recording_groups(X)
    n_rows = np.bincount(rec)
    out = []
    for k, (train, test) in enumerate(cv.split(np.asarray(X), y, groups)):
        for part in (train, test):
            counts = np.bincount(rec[np.asarray(part, dtype=np.intp)], minlength=n_rows.size)
            for i in np.flatnonzero((counts > 0) & (counts < n_rows)):
                if (k, int(i)) not in out:
                    out.append((k, int(i)))
    return sorted(out)


class LeaveOneConditionOut(BaseCrossValidator):
    """Hold out one task condition (all its recordings) at a time; groups read from ``X``.

    ``LeaveOneGroupOut`` with ``groups=condition_groups(X, columns)``, without the need to
    pass the groups: ``cross_val_score(model, X, y, cv=LeaveOneConditionOut())`` cannot cut
    a recording. Passed ``groups`` take precedence.

    Parameters
    ----------
    columns : int or list of int, default=0
        Task-parameter column(s) that define a condition (:func:`condition_groups`).

    Examples
    --------
    >>> X = [[0.1, 0.0], [0.1, 1.0], [0.2, 0.0], [0.2, 1.0], [0.3, 0.0], [0.3, 1.0]]
    >>> [test.tolist() for _, test in LeaveOneConditionOut().split(X)]
    [[0, 1], [2, 3], [4, 5]]
    >>> LeaveOneConditionOut().get_n_splits(X)
    3
    """

    def __init__(self, columns: int | list[int] = 0) -> None:
        self.columns = columns

    def _groups(self, X: ArrayLike, groups: ArrayLike | None) -> NDArray[Any]:
        if groups is not None:
            return np.asarray(groups).reshape(-1)
        if X is None:
            raise ValueError("X: LeaveOneConditionOut reads the conditions from X; got None")
        return condition_groups(X, self.columns)

    def get_n_splits(self, X: Any = None, y: Any = None, groups: Any = None) -> int:
        """Return the number of distinct conditions in ``X`` (or ``groups``)."""
        return int(np.unique(self._groups(X, groups)).size)

    def _iter_test_masks(self, X: Any = None, y: Any = None, groups: Any = None):
        raise NotImplementedError  # split is overridden

    def split(
        self, X: ArrayLike, y: Any = None, groups: ArrayLike | None = None
    ) -> Iterator[tuple[NDArray[np.intp], NDArray[np.intp]]]:
        """Yield ``(train_indices, test_indices)``, one condition held out per split."""
        yield from LeaveOneGroupOut().split(X, y, self._groups(X, groups))


class HeldOutConditions(BaseCrossValidator):
    """One split: train on the rows at ``train_values``, test on those at ``test_values``.

    With the defaults this is the protocol of Kramberger et al. 2016 (§IV): library at
    16 + [0, -2, ..., -12] cm, evaluation at 16 + [-1, -3, ..., -11] cm (values in metres,
    first task parameter).

    Parameters
    ----------
    train_values : array-like, default=PAPER_LIBRARY_DEPTHS
        Condition values whose rows form the training set.
    test_values : array-like, default=PAPER_EVALUATION_DEPTHS
        Condition values whose rows form the test set.
    column : int, default=0
        Task-parameter column compared with the values (when ``groups`` is not given).
    atol : float, default=1e-9
        Tolerance of the comparison (units of the parameter).

    Notes
    -----
    ``split(X, y, groups)`` compares ``groups`` when given, else ``X[:, column]``. Rows at
    neither kind of value are left out. A value that matches no row raises ``ValueError``.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.model_selection import HeldOutConditions
    >>> from asm.model_selection import PAPER_EVALUATION_DEPTHS, PAPER_LIBRARY_DEPTHS
    >>> from asm.synthetic import make_insertion_like_library
    >>> depths = np.round(np.arange(0.04, 0.165, 0.01), 2)  # all 13 depths of the paper
    >>> X, y, _ = make_insertion_like_library(depths, n_samples=20)
    >>> (train, test), = HeldOutConditions().split(X)
    >>> print(np.unique(X[train, 0]).size, np.unique(X[test, 0]).size)
    7 6
    >>> print(PAPER_LIBRARY_DEPTHS, PAPER_EVALUATION_DEPTHS)
    [0.16 0.14 0.12 0.1  0.08 0.06 0.04] [0.15 0.13 0.11 0.09 0.07 0.05]
    """

    def __init__(
        self,
        train_values: ArrayLike = PAPER_LIBRARY_DEPTHS,
        test_values: ArrayLike = PAPER_EVALUATION_DEPTHS,
        column: int = 0,
        atol: float = 1e-9,
    ) -> None:
        self.train_values = train_values
        self.test_values = test_values
        self.column = column
        self.atol = atol

    def get_n_splits(self, X: Any = None, y: Any = None, groups: Any = None) -> int:
        """Return the number of splits: always 1."""
        return 1

    def _iter_test_masks(self, X: Any = None, y: Any = None, groups: Any = None):
        raise NotImplementedError  # split is overridden

    def split(
        self, X: ArrayLike, y: Any = None, groups: ArrayLike | None = None
    ) -> Iterator[tuple[NDArray[np.intp], NDArray[np.intp]]]:
        """Yield the single ``(train_indices, test_indices)`` pair."""
        check_scalar(self.atol, "atol", high=1e3, low_open=False)
        if groups is None:
            Xa, _ = check_table(X, min_features=2)
            if isinstance(self.column, list | tuple):
                raise TypeError(f"column: expected one int, got {self.column!r}")
            (col,) = _columns(self.column, Xa.shape[1] - 1, "column")
            g = Xa[:, col]
        else:
            g = real_values(groups, "groups")
        train = self._match(g, self.train_values, "train_values")
        test = self._match(g, self.test_values, "test_values")
        if np.any(train & test):
            raise ValueError("train_values, test_values: a value is in both sets")
        yield np.flatnonzero(train), np.flatnonzero(test)

    def _match(self, g: NDArray, values: ArrayLike, name: str) -> NDArray[np.bool_]:
        vals = real_values(values, name)
        if vals.size == 0:
            raise ValueError(f"{name}: expected at least one value")
        hit = np.abs(g[:, None] - vals[None, :]) <= self.atol
        missing = vals[~hit.any(axis=0)]
        if missing.size:
            raise ValueError(f"{name}: no rows at {missing.tolist()}")
        return hit.any(axis=1)


#: The former private name, still imported by :mod:`asm._wrench_scores`.
_real_values = real_values
