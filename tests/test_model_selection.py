"""Splitters that keep recordings whole, and the execution-scored cross-validation protocol."""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest
from sklearn.model_selection import (
    GridSearchCV,
    GroupKFold,
    KFold,
    LeaveOneGroupOut,
    cross_val_score,
    cross_validate,
)

from asm.baselines import NearestDemoRegressor
from asm.lwr_rbf import LWRRBFRegressor, RBFEncodingWarning
from asm.model_selection import (
    EXECUTION_METRICS,
    PAPER_EVALUATION_DEPTHS,
    PAPER_LIBRARY_DEPTHS,
    ExecutionScorer,
    HeldOutConditions,
    LeaveOneConditionOut,
    RecordingSplitWarning,
    condition_groups,
    held_out_conditions,
    held_out_rmse,
    held_out_scores,
    recording_groups,
    split_cuts_recordings,
    wrench_rmse,
    wrench_rmse_scorer,
)
from asm.synthetic import make_insertion_like_library
from asm.table import stack_table


def _table():
    """Two recordings at 0.1 m, one at 0.2 m (5 rows each)."""
    s = np.linspace(0, 1, 5)
    return stack_table([[0.1], [0.1], [0.2]], [s, s, s], [s, 2 * s, 3 * s])


# ------------------------------------------------------------------ splitters
def test_recording_groups_separate_repeated_conditions():
    X, _ = _table()
    assert recording_groups(X).tolist() == [0] * 5 + [1] * 5 + [2] * 5
    assert condition_groups(X).tolist() == [0.1] * 10 + [0.2] * 5


def test_leave_one_condition_out_equals_leave_one_group_out_on_the_depth():
    X, y, g = make_insertion_like_library(n_samples=40)
    ours = [(a.tolist(), b.tolist()) for a, b in LeaveOneConditionOut().split(X)]
    ref = [(a.tolist(), b.tolist()) for a, b in LeaveOneGroupOut().split(X, y, g)]
    assert ours == ref and len(ours) == 7
    assert LeaveOneConditionOut().get_n_splits(X) == 7
    # the first held-out condition of LeaveOneGroupOut (sorted groups) is the shallowest
    assert np.unique(X[ours[0][1], 0]).tolist() == [0.04]
    scores = cross_val_score(NearestDemoRegressor(), X, y, cv=LeaveOneConditionOut(), scoring="r2")
    np.testing.assert_allclose(
        scores,
        cross_val_score(NearestDemoRegressor(), X, y, groups=g, cv=LeaveOneGroupOut()),
    )


def test_split_cuts_recordings_flags_kfold_and_clears_group_splitters():
    X, y, g = make_insertion_like_library(n_samples=40)  # 7 recordings x 40 rows
    cuts = split_cuts_recordings(KFold(5), X)
    # 280 rows in folds of 56: every fold boundary but 0/280 falls inside a recording
    assert cuts[:3] == [(0, 1), (1, 1), (1, 2)]
    assert len(cuts) == 8
    for cv, groups in (
        (LeaveOneGroupOut(), g),
        (GroupKFold(3), g),
        (LeaveOneConditionOut(), None),
        (HeldOutConditions(PAPER_LIBRARY_DEPTHS[::2], PAPER_LIBRARY_DEPTHS[1::2]), None),
    ):
        assert split_cuts_recordings(cv, X, y, groups) == []


def test_kfold_cross_val_score_is_bounded_and_group_cv_is_silent():
    X, y, _ = make_insertion_like_library(n_samples=100)
    with pytest.warns(RBFEncodingWarning, match="determines only"):
        with pytest.warns(RecordingSplitWarning, match="look cut"):  # the splitter, named
            kfold = cross_val_score(LWRRBFRegressor(n_basis=20), X, y, cv=KFold(5))
    assert np.all(kfold > -10)  # was about -1e4 with the minimum-norm rule
    with warnings.catch_warnings():
        warnings.simplefilter("error", RBFEncodingWarning)
        warnings.simplefilter("error", RecordingSplitWarning)
        grouped = cross_val_score(LWRRBFRegressor(n_basis=20), X, y, cv=LeaveOneConditionOut())
    assert grouped.shape == (7,) and np.median(grouped) > 0.9


# ------------------------------------------------------------------ execution-scored CV
def fake_execute(estimator, params):
    """Known results: RMSE 10 x depth (N), duration 1 + depth, success below 0.1 m."""
    h = float(params[0])
    return {
        "force_rmse": 10.0 * h,
        "torque_rmse": h,
        "relative_duration": 1.0 + h,
        "peak_force": 100.0 * h,
        "success": h < 0.1,
        "n_recordings": estimator.n_recordings_,
    }


def test_held_out_conditions_keep_the_order_of_the_fold():
    X, _, _ = make_insertion_like_library([0.15, 0.05, 0.09], n_samples=10)
    assert held_out_conditions(X).tolist() == [[0.15], [0.05], [0.09]]


@pytest.mark.parametrize(
    ("metric", "expected"),
    [
        ("force_rmse", -1.0),  # -(1.5 + 0.5) / 2
        ("torque_rmse", -0.1),
        ("relative_duration", -1.1),
        ("peak_force", -10.0),
        ("success", 0.5),
        (lambda r: 2.0 * r["force_rmse"], 2.0),
    ],
)
def test_execution_scorer_averages_the_metric_over_held_out_conditions(metric, expected):
    X, y, _ = make_insertion_like_library([0.15, 0.05], n_samples=10)
    est = NearestDemoRegressor().fit(X, y)
    scorer = ExecutionScorer(fake_execute, metric)
    assert scorer(est, X, y) == pytest.approx(expected)
    assert [p.tolist() for p, _ in scorer.last_results_] == [[0.15], [0.05]]


def test_execution_scorer_in_cross_validate_and_grid_search():
    X, y, g = make_insertion_like_library(PAPER_LIBRARY_DEPTHS, n_samples=20)
    scorer = ExecutionScorer(fake_execute, ["force_rmse", "success"])
    res = cross_validate(
        NearestDemoRegressor(), X, y, groups=g, cv=LeaveOneGroupOut(), scoring=scorer
    )
    # LeaveOneGroupOut holds out 0.04, 0.06, ..., 0.16 m in turn
    np.testing.assert_allclose(res["test_force_rmse"], -10 * np.sort(PAPER_LIBRARY_DEPTHS))
    np.testing.assert_allclose(res["test_success"], [1, 1, 1, 0, 0, 0, 0])
    # the scorer sees the model fitted on the training folds only (6 of 7 recordings)
    counts = ExecutionScorer(lambda e, p: {"force_rmse": -e.n_recordings_}).__call__
    assert counts(NearestDemoRegressor().fit(X[g != 0.16], y[g != 0.16]), X[g == 0.16]) == 6
    search = GridSearchCV(
        LWRRBFRegressor(n_basis=10),
        {"degree": [0, 1]},
        cv=LeaveOneGroupOut(),
        scoring=ExecutionScorer(fake_execute, "force_rmse"),
    ).fit(X, y, groups=g)
    assert search.best_score_ == pytest.approx(-10 * PAPER_LIBRARY_DEPTHS.mean())


def test_execution_scorer_runs_folds_in_parallel_and_pickles():
    X, y, _ = make_insertion_like_library(PAPER_EVALUATION_DEPTHS, n_samples=10)
    est = NearestDemoRegressor().fit(X, y)
    scorer = ExecutionScorer(fake_execute, "peak_force", n_jobs=2)
    assert scorer(est, X) == pytest.approx(-100 * PAPER_EVALUATION_DEPTHS.mean())
    assert pickle.loads(pickle.dumps(scorer))(est, X) == scorer(est, X)
    assert "fake_execute" in repr(scorer)


def test_execution_scorer_rejects_unknown_metrics_and_propagates_nan():
    with pytest.raises(ValueError, match="metric: unknown metric 'rmse'"):
        ExecutionScorer(fake_execute, "rmse")
    with pytest.raises(ValueError, match="at least one"):
        ExecutionScorer(fake_execute, [])
    assert set(EXECUTION_METRICS) >= {"force_rmse", "relative_duration", "peak_force", "success"}
    X, y, _ = make_insertion_like_library([0.1], n_samples=10)
    est = NearestDemoRegressor().fit(X, y)
    nan = ExecutionScorer(lambda e, p: {"relative_duration": float("nan")}, "relative_duration")
    assert np.isnan(nan(est, X))


# ----------------------------------------------------------------------------- units apart


def test_wrench_rmse_keeps_forces_and_torques_apart():
    y = np.zeros((4, 6))
    pred = np.zeros((4, 6))
    pred[:, 0] = [1.0, -1.0, 1.0, -1.0]  # Fx off by 1 N
    pred[:, 2] = 2.0  # Fz off by 2 N
    pred[:, 5] = 0.3  # Mz off by 0.3 N m
    out = wrench_rmse(y, pred, per_channel=True)
    assert out["rmse_force_N"] == pytest.approx(np.sqrt((1 + 4) / 3))
    assert out["rmse_torque_Nm"] == pytest.approx(np.sqrt(0.09 / 3))
    assert out["rmse_mixed_units"] == pytest.approx(np.sqrt((1 + 4 + 0.09) / 6))
    assert out["rmse_Fx_N"] == pytest.approx(1.0) and out["rmse_Fz_N"] == pytest.approx(2.0)
    assert out["rmse_Mz_Nm"] == pytest.approx(0.3) and out["rmse_Fy_N"] == 0.0
    # Girgin and Ugur's names: Tz is a torque; a channel of unknown unit is neither
    two = wrench_rmse(y[:, :3], pred[:, [0, 5, 2]], channel_names=["Fx", "Tz", "pressure"])
    assert two["rmse_force_N"] == pytest.approx(1.0)
    assert two["rmse_torque_Nm"] == pytest.approx(0.3)
    assert wrench_rmse(y[:, :1], pred[:, :1], channel_names=["Fx"])["rmse_torque_Nm"] is None
    with pytest.raises(ValueError, match="channel_names: expected 6 names"):
        wrench_rmse(y, pred, channel_names=["Fx"])


def test_held_out_scores_mixed_units_equals_held_out_rmse():
    X, y, g = make_insertion_like_library([0.16, 0.12, 0.08], n_samples=30, random_state=0)
    model = LWRRBFRegressor(n_basis=10)
    mixed = held_out_rmse(model, X, y, groups=g)
    scores = held_out_scores(model, X, y, groups=g, per_channel=True)
    assert sorted(scores) == sorted(mixed)
    for cond, s in scores.items():
        assert s["rmse_mixed_units"] == pytest.approx(mixed[cond], rel=1e-12)
        channels = [s[f"rmse_{c}"] for c in ("Fx_N", "Fy_N", "Fz_N", "Mx_Nm", "My_Nm", "Mz_Nm")]
        # the groups are the root mean square of their channels'
        assert s["rmse_force_N"] == pytest.approx(np.sqrt(np.mean(np.square(channels[:3]))))
        assert s["rmse_torque_Nm"] == pytest.approx(np.sqrt(np.mean(np.square(channels[3:]))))


def test_wrench_rmse_scorer_in_cross_val_score():
    X, y, g = make_insertion_like_library([0.16, 0.12, 0.08], n_samples=30, random_state=0)
    model = LWRRBFRegressor(n_basis=10)
    force = cross_val_score(
        model, X, y, groups=g, cv=LeaveOneGroupOut(), scoring=wrench_rmse_scorer("force")
    )
    fz = cross_val_score(
        model, X, y, groups=g, cv=LeaveOneGroupOut(), scoring=wrench_rmse_scorer("Fz")
    )
    scores = held_out_scores(model, X, y, groups=g, per_channel=True)
    np.testing.assert_allclose(-force, [scores[c]["rmse_force_N"] for c in (0.08, 0.12, 0.16)])
    np.testing.assert_allclose(-fz, [scores[c]["rmse_Fz_N"] for c in (0.08, 0.12, 0.16)])
    est = model.fit(X, y)
    with pytest.raises(ValueError, match="part: no channel 'Fw'"):
        wrench_rmse_scorer("Fw")(est, X, y)


def test_execution_scorer_per_channel_metric():
    X, y, _ = make_insertion_like_library([0.15, 0.05], n_samples=10)
    est = NearestDemoRegressor().fit(X, y)

    def execute(e, p):
        return {"force_rmse": 1.0, "rmse_Fz_N": 10 * p[0], "rmse_Mz_Nm": p[0]}

    scores = ExecutionScorer(execute, ["force_rmse", "rmse_Fz_N", "rmse_Mz_Nm"])(est, X, y)
    assert scores == pytest.approx({"force_rmse": -1.0, "rmse_Fz_N": -1.0, "rmse_Mz_Nm": -0.1})
    with pytest.raises(KeyError, match="no 'rmse_Fx_N'"):
        ExecutionScorer(execute, "rmse_Fx_N")(est, X, y)
