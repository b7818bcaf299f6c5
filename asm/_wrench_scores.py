"""Scores of a wrench prediction per part: force (N) and torque (N·m) apart, per channel.

:func:`wrench_rmse` scores one prediction; :func:`held_out_rmse` (all channels together) and
:func:`held_out_scores` (force and torque apart) score a model on each held-out condition;
:func:`wrench_rmse_scorer` is the scikit-learn scorer of one part. Re-exported by
:mod:`asm.model_selection`, whose notes define the RMSE of a group of channels.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from sklearn.base import clone
from sklearn.model_selection import LeaveOneGroupOut

from asm._splitters import _real_values, condition_groups
from asm.table import check_table

__all__ = ["held_out_rmse", "held_out_scores", "wrench_rmse", "wrench_rmse_scorer"]


def held_out_rmse(
    model: Any,
    X: ArrayLike,
    y: ArrayLike,
    *,
    groups: ArrayLike | None = None,
    cv: Any = None,
) -> dict[float, float]:
    """Root-mean-square error of a model on each held-out condition.

    Parameters
    ----------
    model : estimator
        Unfitted regressor (cloned for every split).
    X : array-like of shape (n_samples, n_params + 1)
        Estimator table.
    y : array-like of shape (n_samples, n_channels)
        Wrench.
    groups : array-like of shape (n_samples,), optional
        Condition of each row; default :func:`condition_groups` of ``X``.
    cv : splitter, optional
        Default ``LeaveOneGroupOut()``; :class:`HeldOutConditions` for the paper's split.

    Returns
    -------
    dict of float to float
        Held-out condition value -> RMSE over its rows and all channels: with a wrench this
        mixes N and N·m (``rmse_mixed_units`` of :func:`held_out_scores`, which also gives
        the force and torque RMSE separately).

    Examples
    --------
    >>> from sklearn.model_selection import LeaveOneGroupOut
    >>> from asm import LWRRBFRegressor
    >>> from asm.model_selection import held_out_rmse
    >>> from asm.synthetic import make_insertion_like_library
    >>> X, y, depth = make_insertion_like_library([0.04, 0.08, 0.12], n_samples=40, random_state=0)
    >>> rmse = held_out_rmse(LWRRBFRegressor(n_basis=10), X, y, groups=depth, cv=LeaveOneGroupOut())
    >>> print(sorted(rmse), round(rmse[0.08], 2))
    [0.04, 0.08, 0.12] 0.24
    """
    Xa, ya = check_table(X, y)
    g = condition_groups(Xa) if groups is None else _real_values(groups, "groups", len(Xa))
    cv = LeaveOneGroupOut() if cv is None else cv
    if isinstance(cv, str | bytes) or not callable(getattr(cv, "split", None)):
        raise TypeError(f"cv: expected a scikit-learn splitter (with split) or None, got {cv!r}")
    out: dict[float, float] = {}
    for train, test in cv.split(Xa, ya, g):
        est = clone(model).fit(Xa[train], ya[train])
        pred = np.asarray(est.predict(Xa[test])).reshape(len(test), -1)
        for value in np.unique(g[test]):
            rows = g[test] == value
            err = pred[rows] - ya[test][rows]
            out[float(value)] = float(np.sqrt(np.mean(err * err)))
    return out


def _channel_kind(name: str) -> str | None:
    """``"force"`` for ``F...`` channels, ``"torque"`` for ``M...`` / ``T...``, else None."""
    if len(name) >= 2 and name[0] == "F":
        return "force"
    if len(name) >= 2 and name[0] in "MT":
        return "torque"
    return None


def _channel_unit(name: str) -> str:
    kind = _channel_kind(name)
    return {"force": "_N", "torque": "_Nm"}.get(kind or "", "")


def _names_for(n: int, channel_names: Any) -> list[str]:
    if channel_names is None:
        from asm.data import DEFAULT_CHANNELS

        if n == len(DEFAULT_CHANNELS):
            return list(DEFAULT_CHANNELS)
        return [f"y{i}" for i in range(n)]
    if isinstance(channel_names, str) or len(channel_names) != n:
        raise ValueError(
            f"channel_names: expected {n} names (one per column of y), got {channel_names!r}"
        )
    return [str(c) for c in channel_names]


def wrench_rmse(
    y_true: ArrayLike,
    y_pred: ArrayLike,
    *,
    channel_names: Any = None,
    per_channel: bool = False,
) -> dict[str, float | None]:
    """Force (N) and torque (N·m) RMSE of a prediction, separately; per channel on request.

    Parameters
    ----------
    y_true, y_pred : array-like of shape (n_samples, n_channels)
        Recorded and predicted channels.
    channel_names : sequence of str, optional
        Names of the columns (default ``Fx .. Mz`` for six, else ``y0, y1, ...``): ``F...``
        are forces (N), ``M...`` / ``T...`` torques (N·m).
    per_channel : bool, default=False
        Also report each channel: ``rmse_<name>_N`` / ``rmse_<name>_Nm`` (``rmse_<name>``
        for a channel of unknown unit).

    Returns
    -------
    dict
        ``rmse_force_N`` (None without force channels), ``rmse_torque_Nm`` (None without
        torque channels), ``rmse_mixed_units`` (all channels together, N and N·m mixed: the
        number :func:`held_out_rmse` gives); see the module notes for the definition.

    Examples
    --------
    >>> wrench_rmse([[0, 0, 0, 0, 0, 0]], [[3, 0, 0, 0.6, 0, 0]], per_channel=True)["rmse_Fx_N"]
    3.0
    """
    yt = np.asarray(y_true, dtype=np.float64)
    yp = np.asarray(y_pred, dtype=np.float64)
    yt = yt.reshape(len(yt), -1)
    yp = yp.reshape(len(yp), -1)
    if yt.shape != yp.shape or yt.size == 0:
        raise ValueError(
            f"y_pred: expected the shape of y_true {yt.shape} (non-empty), got {yp.shape}"
        )
    names = _names_for(yt.shape[1], channel_names)
    sq = (yp - yt) ** 2
    kinds = [_channel_kind(n) for n in names]

    def group(kind: str) -> float | None:
        cols = [i for i, k in enumerate(kinds) if k == kind]
        return float(np.sqrt(np.mean(sq[:, cols]))) if cols else None

    out: dict[str, float | None] = {
        "rmse_force_N": group("force"),
        "rmse_torque_Nm": group("torque"),
        "rmse_mixed_units": float(np.sqrt(np.mean(sq))),
    }
    if per_channel:
        for i, n in enumerate(names):
            out[f"rmse_{n}{_channel_unit(n)}"] = float(np.sqrt(np.mean(sq[:, i])))
    return out


def held_out_scores(
    model: Any,
    X: ArrayLike,
    y: ArrayLike,
    *,
    groups: ArrayLike | None = None,
    cv: Any = None,
    channel_names: Any = None,
    per_channel: bool = False,
) -> dict[float, dict[str, float | None]]:
    """Force and torque RMSE of a model on each held-out condition (:func:`wrench_rmse`).

    Parameters
    ----------
    model : estimator
        Unfitted regressor (cloned for every split).
    X : array-like of shape (n_samples, n_params + 1)
        Estimator table.
    y : array-like of shape (n_samples, n_channels)
        Wrench.
    groups : array-like of shape (n_samples,), optional
        Condition of each row; default :func:`condition_groups` of ``X``.
    cv : splitter, optional
        Default ``LeaveOneGroupOut()``; :class:`HeldOutConditions` for the paper's split.
    channel_names : sequence of str, optional
        Names of the columns of ``y`` (default ``Fx .. Mz`` for six).
    per_channel : bool, default=False
        Also each channel's RMSE.

    Returns
    -------
    dict of float to dict
        Held-out condition value -> the figures of :func:`wrench_rmse` over its rows.

    Examples
    --------
    >>> from sklearn.model_selection import LeaveOneGroupOut
    >>> from asm import NearestDemoRegressor
    >>> from asm.model_selection import held_out_scores
    >>> from asm.synthetic import make_insertion_like_library
    >>> X, y, depth = make_insertion_like_library([0.04, 0.08, 0.12], n_samples=40, random_state=0)
    >>> scores = held_out_scores(NearestDemoRegressor(), X, y, groups=depth, cv=LeaveOneGroupOut())
    >>> print({k: round(v, 2) for k, v in scores[0.08].items()})
    {'rmse_force_N': 2.19, 'rmse_torque_Nm': 0.02, 'rmse_mixed_units': 1.55}
    """
    Xa, ya = check_table(X, y)
    names = _names_for(ya.shape[1], channel_names)
    g = condition_groups(Xa) if groups is None else _real_values(groups, "groups", len(Xa))
    cv = LeaveOneGroupOut() if cv is None else cv
    if isinstance(cv, str | bytes) or not callable(getattr(cv, "split", None)):
        raise TypeError(f"cv: expected a scikit-learn splitter (with split) or None, got {cv!r}")
    out: dict[float, dict[str, float | None]] = {}
    for train, test in cv.split(Xa, ya, g):
        est = clone(model).fit(Xa[train], ya[train])
        pred = np.asarray(est.predict(Xa[test])).reshape(len(test), -1)
        for value in np.unique(g[test]):
            rows = g[test] == value
            out[float(value)] = wrench_rmse(
                ya[test][rows], pred[rows], channel_names=names, per_channel=per_channel
            )
    return out


def wrench_rmse_scorer(part: str = "force", *, channel_names: Any = None) -> Any:
    """Make a scikit-learn scorer ``scorer(estimator, X, y) = -RMSE`` of one part of the wrench.

    Parameters
    ----------
    part : str, default="force"
        ``"force"`` (N), ``"torque"`` (N·m), ``"mixed_units"`` (all channels) or a channel
        name (e.g. ``"Fz"``).
    channel_names : sequence of str, optional
        Names of the columns of ``y`` (default ``Fx .. Mz`` for six).

    Returns
    -------
    callable
        For ``scoring=`` of ``cross_val_score``, ``cross_validate``, ``GridSearchCV``
        (higher is better: the negated RMSE).

    Examples
    --------
    >>> from sklearn.dummy import DummyRegressor
    >>> import numpy as np
    >>> X = np.array([[0.1, 0.0], [0.1, 1.0]])
    >>> y = np.array([[1.0, 0, 0, 0, 0, 2.0], [-1.0, 0, 0, 0, 0, -2.0]])
    >>> est = DummyRegressor().fit(X, y)
    >>> wrench_rmse_scorer("force")(est, X, y), wrench_rmse_scorer("Mz")(est, X, y)
    (-0.5773502691896257, -2.0)
    """
    if not isinstance(part, str) or not part:
        raise ValueError(
            f"part: expected 'force', 'torque', 'mixed_units' or a channel, got {part!r}"
        )

    def scorer(estimator: Any, X: ArrayLike, y: ArrayLike) -> float:
        ya = np.asarray(y, dtype=np.float64)
        ya = ya.reshape(len(ya), -1)
        names = _names_for(ya.shape[1], channel_names)
        pred = np.asarray(estimator.predict(X)).reshape(ya.shape)
        if part in ("force", "torque", "mixed_units"):
            key = {"force": "rmse_force_N", "torque": "rmse_torque_Nm"}.get(
                part, "rmse_mixed_units"
            )
            value = wrench_rmse(ya, pred, channel_names=names)[key]
            if value is None:
                raise ValueError(f"part: no {part} channels among {names}")
            return -float(value)
        if part not in names:
            raise ValueError(f"part: no channel {part!r}; y's channels are {names}")
        i = names.index(part)
        return -float(np.sqrt(np.mean((pred[:, i] - ya[:, i]) ** 2)))

    scorer.__name__ = f"neg_rmse_{part}"
    return scorer
