"""The evaluation protocol of Kramberger et al. 2016 (§IV); cross-validation by condition.

Kramberger et al. 2016 (§IV) record the library at hole depths
16 + [0, -2, ..., -12] cm and evaluate the generalized skill at the six depths in between,
16 + [-1, -3, ..., -11] cm. :data:`PAPER_LIBRARY_DEPTHS` and :data:`PAPER_EVALUATION_DEPTHS`
hold them in metres.

Which splitter, and why
-----------------------
A row of the estimator table (:mod:`asm.table`) is one sample of one recording, and the
sensory models encode *whole recordings* (a profile over the progress ``s`` in ``[0, 1]``).
A splitter that ignores the recordings -- scikit-learn's default ``KFold`` for
``cross_val_score(model, X, y)``, ``ShuffleSplit``, ``train_test_split`` -- cuts a recording
in two: the model is trained on part of a profile and tested on the rest of the *same*
recording, which measures neither generalization to a new condition nor anything useful
(an RBF encoding fitted to half a profile is undetermined on the other half;
:class:`asm.lwr_rbf.LWRRBFRegressor` then warns, naming the recording, and regularises).
Split by *condition* instead:

- ``cv=LeaveOneConditionOut()`` (:class:`LeaveOneConditionOut`): hold out one task
  condition (e.g. one depth) at a time; the groups come from ``X`` itself, so nothing can be
  forgotten. The same as ``cv=LeaveOneGroupOut(), groups=condition_groups(X)``::

    cross_val_score(LWRRBFRegressor(), X, y, groups=condition_groups(X),
                    cv=LeaveOneGroupOut(), scoring="neg_root_mean_squared_error")

- ``GroupKFold(k)`` with ``groups=condition_groups(X)``: k folds of whole conditions;
- :class:`HeldOutConditions`: the paper's split (train on the library depths, test on the
  evaluation depths), one split;
- ``groups=recording_groups(X)`` (:func:`recording_groups`): one group per recording, for
  several recordings at one condition (holds out recordings, not conditions: a repeated
  condition stays in training, so this measures repeatability rather than generalization).

:func:`split_cuts_recordings` checks any splitter against a table. A splitter that cuts
recordings anyway is noticed by the model itself: every sensory model's ``fit`` warns with a
:class:`RecordingSplitWarning` when its training table's recordings have rows missing inside
them or at their ends (:func:`cut_recordings`), so ``cross_val_score(model, X, y, cv=5)``
does not run silently. :func:`held_out_rmse`
scores a model per held-out condition (offline: predicted against recorded wrench), over all
channels; that one number mixes newtons and newton-metres. :func:`held_out_scores` and
:func:`wrench_rmse` report the force (N) and torque (N·m) RMSE separately, per channel on
request, with the combined number as ``rmse_mixed_units``; :func:`wrench_rmse_scorer` is the
scikit-learn scorer of one of them.

Scaling the task parameters
---------------------------
The progress ``s`` must stay in ``[0, 1]``, so a ``StandardScaler`` in front of a sensory model
must leave the last column alone (one on every column is refused, with this hint)::

    from sklearn.compose import ColumnTransformer
    scale_params = ColumnTransformer([("scale", StandardScaler(), slice(0, -1))],
                                     remainder="passthrough")  # s passed through, last
    make_pipeline(scale_params, LWRRBFRegressor())

With ``bandwidth="auto"`` the LWR-RBF prediction is the same as on the raw table (the
automatic kernel radius scales with the parameters). ``docs/migration.md`` maps other
libraries' calls onto asm's.

RMSE of a group of channels
---------------------------
``sqrt(mean over the rows and the group's channels of (prediction - recording)^2)``: the
root mean square *per component* (the mean, not the sum, over the channels), so that the
force, torque and all-channel figures are comparable with each other and with the RMSE of
a single channel. (``sqrt(mean_t ||F_pred - F||^2)``, the norm of the force error, is
``sqrt(3)`` times the force figure for three force channels.) Force channels are those named
``F...`` (``Fx, Fy, Fz``); torque channels ``M...`` or ``T...`` (``Mx``, ``Tz``, ...).

Scored by execution
-------------------
The offline RMSE ranks models by how well they predict a recorded wrench; what matters is
how the skill *executes* with the model as its reference. :class:`ExecutionScorer` is a
scikit-learn scorer that executes the skill at each held-out condition of a test fold
through a callable (a simulation, a robot) and averages a metric of the executions; it is
used as ``scoring=`` in ``cross_validate``, ``cross_val_score`` and ``GridSearchCV``.
:mod:`asm` stays simulator-free: ``sim.insertion.scoring.InsertionScorer`` supplies the
peg-in-hole execution.

Where it lives
--------------
The splitters and groups are in :mod:`asm._splitters`, the wrench scores in
:mod:`asm._wrench_scores`, the execution scorer in :mod:`asm._execution_scoring`; all are
re-exported here. :func:`plot_held_out`, the figure comparing models on held-out
conditions, is defined here.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from sklearn.base import clone
from sklearn.model_selection import LeaveOneGroupOut

from asm._execution_scoring import EXECUTION_METRICS, ExecutionScorer, held_out_conditions
from asm._splitters import (
    PAPER_EVALUATION_DEPTHS,
    PAPER_LIBRARY_DEPTHS,
    HeldOutConditions,
    LeaveOneConditionOut,
    RecordingSplitWarning,
    condition_groups,
    cut_recordings,
    real_values,
    recording_groups,
    split_cuts_recordings,
)
from asm._wrench_scores import held_out_rmse, held_out_scores, wrench_rmse, wrench_rmse_scorer
from asm.table import check_table

__all__ = [
    "EXECUTION_METRICS",
    "PAPER_EVALUATION_DEPTHS",
    "PAPER_LIBRARY_DEPTHS",
    "ExecutionScorer",
    "HeldOutConditions",
    "LeaveOneConditionOut",
    "RecordingSplitWarning",
    "condition_groups",
    "cut_recordings",
    "held_out_conditions",
    "held_out_rmse",
    "held_out_scores",
    "plot_held_out",
    "recording_groups",
    "split_cuts_recordings",
    "wrench_rmse",
    "wrench_rmse_scorer",
]


def plot_held_out(
    models: dict[str, Any],
    X: ArrayLike,
    y: ArrayLike,
    *,
    cv: Any = None,
    groups: ArrayLike | None = None,
    show_condition: float | None = None,
    channel: int = 2,
    channel_name: str = "Fz [N]",
) -> Any:
    """Figure comparing models on held-out conditions (e.g. Kramberger et al. 2016, §IV).

    Left: the recorded channel at one held-out condition and each model's prediction there.
    Right: each model's RMSE per held-out condition (:func:`held_out_rmse`).

    Parameters
    ----------
    models : dict of str to estimator
        Label -> unfitted regressor.
    X, y : array-like
        Estimator table and channels.
    cv : splitter, optional
        Default ``LeaveOneGroupOut()``; :class:`HeldOutConditions` for the paper's split.
    groups : array-like, optional
        Condition of each row; default :func:`condition_groups`.
    show_condition : float, optional
        Held-out condition drawn on the left; default the first one.
    channel : int, default=2
        Column of ``y`` drawn on the left.
    channel_name : str, default="Fz [N]"
        Axis label of that channel.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from sklearn.model_selection import LeaveOneGroupOut
    >>> from asm import LWRRBFRegressor, NearestDemoRegressor
    >>> from asm.model_selection import EXECUTION_METRICS, plot_held_out
    >>> from asm.synthetic import make_insertion_like_library
    >>> X, y, depth = make_insertion_like_library([0.04, 0.08, 0.12], n_samples=40, random_state=0)
    >>> models = {"lwr": LWRRBFRegressor(n_basis=10), "nearest": NearestDemoRegressor()}
    >>> fig = plot_held_out(models, X, y, cv=LeaveOneGroupOut(), groups=depth)
    >>> print(type(fig).__name__, sorted(EXECUTION_METRICS)[:2])
    Figure ['force_rmse', 'peak_force']
    >>> matplotlib.pyplot.close(fig)
    """
    import matplotlib.pyplot as plt

    Xa, ya = check_table(X, y)
    g = condition_groups(Xa) if groups is None else real_values(groups, "groups", len(Xa))
    cv = LeaveOneGroupOut() if cv is None else cv
    if isinstance(cv, str | bytes) or not callable(getattr(cv, "split", None)):
        raise TypeError(f"cv: expected a scikit-learn splitter (with split) or None, got {cv!r}")
    fig, (ax_p, ax_e) = plt.subplots(1, 2, figsize=(11, 4))
    for label, model in models.items():
        scores = held_out_rmse(model, Xa, ya, groups=g, cv=cv)
        conds = sorted(scores)
        ax_e.plot(conds, [scores[c] for c in conds], "o-", label=label)
    shown = False
    for train, test in cv.split(Xa, ya, g):
        held = np.unique(g[test])
        cond = held[0] if show_condition is None else show_condition
        if not np.any(np.isclose(held, cond)):
            continue
        rows = test[np.isclose(g[test], cond)]
        ax_p.plot(Xa[rows, -1], ya[rows, channel], color="k", lw=2, label="recorded (held out)")
        for label, model in models.items():
            est = clone(model).fit(Xa[train], ya[train])
            pred = np.asarray(est.predict(Xa[rows])).reshape(len(rows), -1)
            ax_p.plot(Xa[rows, -1], pred[:, channel], label=label)
        ax_p.set_title(f"held-out condition {cond:g}")
        shown = True
        break
    if not shown:
        raise ValueError(f"show_condition: {show_condition!r} is not a held-out condition")
    ax_p.set_xlabel("progress s")
    ax_p.set_ylabel(channel_name)
    ax_p.legend()
    ax_e.set_xlabel("held-out condition")
    ax_e.set_ylabel("RMSE (all channels)")
    ax_e.legend()
    fig.tight_layout()
    return fig
