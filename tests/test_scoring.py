"""Cross-validation scored by executing the peg-in-hole skill (sim.insertion.scoring).

A small library (LWR-4, round peg, 16/12/8 cm, the experiment's quick configuration) is
recorded once per session. The known answers are the quick experiment's two executions at
13 cm, built by hand in the same process (:func:`sim.insertion.runs.run_one` with the models
fitted on the library): the scorer builds the same skill and runs the same execution, so within
one process it reproduces them to round-off. Across machines a contact simulation differs at
about 1e-6 N (seen between two x86-64 CPUs), so the published figure is checked only at
:data:`ACROSS_MACHINES`.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from sklearn.model_selection import GridSearchCV, LeaveOneGroupOut, cross_val_score, cross_validate

from asm.lwr_rbf import LWRRBFRegressor
from asm.model_selection import HeldOutConditions
from sim.insertion.scoring import (
    InsertionScorer,
    closed_loop_model_selection,
    execution_cv_rows,
    force_rmse_score,
    method_model,
)

LIB = (0.16, 0.12, 0.08)
#: force-tracking RMSE (N) of the quick experiment at 13 cm, LWR-4 round peg, seed 0, on the
#: library recorded as the paper recorded it (the LWR-4 replays the guided motion and
#: estimates the wrench from its joint torques, sim.insertion.replay; the default since
#: 2026-12-25), measured then on one x86-64 machine
QUICK_LWR_RMSE, QUICK_NEAREST_RMSE = 0.25670, 0.32589
#: the same on the guided library (wrist sensor during the guiding, ``recording="guided"``),
#: as measured when these tests were written; an AMD EPYC gives them 1e-6 N apart
GUIDED_LWR_RMSE = 0.46418
#: tolerance of those figures across machines (N): 100 x the cross-CPU spread seen (1e-6 N),
#: 90 x below the smallest model difference these tests tell apart (0.09 N between bandwidths)
ACROSS_MACHINES = 1e-3
#: within one process the same execution is the same floating-point sequence
SAME_PROCESS = 1e-12


@pytest.fixture(scope="module")
def scorer():
    return InsertionScorer(library_depths=LIB, metric=["force_rmse", "success", "peak_force"])


@pytest.fixture(scope="module")
def table(scorer):
    return scorer.table(held_out=(0.13,))


@pytest.fixture(scope="module")
def reference(scorer, table):
    """The quick experiment's executions at 13 cm, by hand: force RMSE (N) per method."""
    from asm.dmp import CartesianDMP
    from asm.generalization import MovementGeneralizer
    from sim.insertion.experiment import ExperimentConfig
    from sim.insertion.runs import run_one
    from sim.insertion.scoring import execution_figures

    X, y, depth = table
    lib = depth != 0.13
    cfg = ExperimentConfig(alpha_s=0.03, seed=0)
    dmp = CartesianDMP(n_basis=cfg.dmp_n_basis, alpha_z=cfg.dmp_alpha_z)
    movement = MovementGeneralizer(out_of_range="nearest", dmp=dmp).fit(scorer.library)
    out = {}
    for name in ("lwr", "nearest"):
        model = method_model(name).fit(X[lib], y[lib])
        res = run_one("lwr4", "round", 0.13, name, "cartesian_admittance", movement, model, cfg)
        out[name] = execution_figures(res)["force_rmse"]
    return out


@pytest.fixture(scope="module")
def guided_scorer():
    """A scorer on the guided library (the wrist sensor's wrench during the guiding)."""
    from sim.insertion.demonstrator import record_library

    return InsertionScorer(library=record_library("lwr4", "round", LIB, seed=0, recording="guided"))


def test_the_reference_is_the_published_quick_figure(reference):
    assert reference["lwr"] == pytest.approx(QUICK_LWR_RMSE, abs=ACROSS_MACHINES)
    assert reference["nearest"] == pytest.approx(QUICK_NEAREST_RMSE, abs=ACROSS_MACHINES)


def test_scorer_reproduces_the_experiment_in_cross_validate(scorer, table, reference):
    X, y, depth = table
    assert np.unique(depth).tolist() == [0.08, 0.12, 0.13, 0.16]
    cv = HeldOutConditions(LIB, (0.13,))
    lwr = cross_validate(method_model("lwr"), X, y, cv=cv, scoring=scorer)
    assert lwr["test_force_rmse"][0] == pytest.approx(-reference["lwr"], abs=SAME_PROCESS)
    assert lwr["test_success"][0] == 1.0 and -25 < lwr["test_peak_force"][0] < -5
    near = cross_val_score(
        method_model("nearest"), X, y, cv=cv, scoring=InsertionScorer(library=scorer.library)
    )
    assert near[0] == pytest.approx(-reference["nearest"], abs=SAME_PROCESS)
    # offline on the same split: the held-out demonstration, force channels only (N)
    off = cross_val_score(method_model("lwr"), X, y, cv=cv, scoring=force_rmse_score)
    assert 0.2 < -off[0] < 3.0


def test_leave_one_depth_out_leaves_it_out_of_the_movement_too(scorer, table):
    X, y, depth = table
    lib = depth != 0.13
    sc = InsertionScorer(library=scorer.library, metric="success")
    scores = cross_val_score(
        method_model("lwr"), X[lib], y[lib], groups=depth[lib], cv=LeaveOneGroupOut(), scoring=sc
    )
    assert scores.shape == (3,) and set(scores) <= {0.0, 1.0}
    # one movement per held-out depth, each fitted on the two other recordings
    assert sorted(sc.executor()._movements) == [(0, 1), (0, 2), (1, 2)]
    assert sc.executor().movement([]) is not sc.executor().movement([0.12])


def test_grid_search_over_bandwidth_scored_in_closed_loop(guided_scorer):
    # on the guided library: on the replayed one the two bandwidths track alike (0.258 vs
    # 0.257 N at seed 0), so the ranking below is a property of the guided recording
    X, y, _ = guided_scorer.table(held_out=(0.13,))
    search = GridSearchCV(
        LWRRBFRegressor(out_of_range="nearest"),
        {"bandwidth": [0.03, 0.06]},
        cv=HeldOutConditions(LIB, (0.13,)),
        scoring=InsertionScorer(library=guided_scorer.library),
        refit=False,
    ).fit(X, y)
    narrow, wide = search.cv_results_["mean_test_score"]
    # 6 cm (the auto bandwidth, 1.5 x the 4 cm spacing): the experiment's reference
    # the auto bandwidth is 0.06 m up to round-off, and the contact simulation turns that
    # round-off into 1e-6 N (1.3e-6 N on an AMD EPYC): the cross-machine tolerance applies
    assert wide == pytest.approx(-GUIDED_LWR_RMSE, abs=ACROSS_MACHINES)
    # 3 cm: the locally linear fit sees 12 and 16 cm only (8 cm drops out of the kernel),
    # a different reference that tracks worse (0.556 N at seed 0)
    assert -0.7 < narrow < wide - 0.05
    assert search.cv_results_["rank_test_score"].tolist() == [2, 1]


def test_rows_of_a_closed_loop_cv_and_a_failing_model(scorer, table, reference):
    X, y, depth = table
    cv = HeldOutConditions(LIB, (0.13,))
    bad = LWRRBFRegressor(bandwidth=0.001)  # 13 cm lies outside every kernel: raises
    rows = execution_cv_rows(["lwr", "bad"], [method_model("lwr"), bad], scorer, X, y, depth, cv)
    assert [r["model"] for r in rows] == ["lwr", "bad"]
    assert rows[0]["held_out_cm"] == 13.0 and rows[0]["error"] is None
    assert rows[0]["force_rmse_N"] == pytest.approx(reference["lwr"], abs=SAME_PROCESS)
    assert rows[0]["success"] is True and rows[0]["relative_duration"] > 1.0
    assert rows[1]["force_rmse_N"] is None and "outside the kernel support" in rows[1]["error"]


def test_scorer_pickles_without_its_movement_cache(scorer):
    sc = InsertionScorer(library=scorer.library)
    sc.executor().movement([0.12])
    copy = pickle.loads(pickle.dumps(sc))
    assert copy._executor is None and copy.library is not None
    assert "robot='lwr4'" in repr(copy)
    with pytest.raises(ValueError, match="scheme"):
        InsertionScorer(scheme="impedance")


@pytest.mark.slow
def test_closed_loop_model_selection_writes_figure_and_tables(scorer, reference, tmp_path):
    res = closed_loop_model_selection(
        models=("lwr", "nearest"),
        seeds=(0,),
        library_depths=LIB,
        eval_depths=(0.13,),
        bandwidths=(0.06,),
        n_jobs=1,
        out=tmp_path,
    )
    lwr, near = res["models"]
    # its own library, recorded by the same teacher with the same seed in this process
    assert lwr["closed_loop_force_rmse"] == pytest.approx(-reference["lwr"], abs=SAME_PROCESS)
    assert near["closed_loop_force_rmse"] == pytest.approx(-reference["nearest"], abs=SAME_PROCESS)
    assert (lwr["rank_closed_loop"], near["rank_closed_loop"]) == (1, 2)
    # offline (leave one library depth out) LWR 1.53 N < nearest 1.57 N: the same ranking
    assert (lwr["rank_offline_logo"], near["rank_offline_logo"]) == (1, 2)
    assert res["rho"][0] == pytest.approx(1.0) and res["rho_mean"] == pytest.approx(1.0)
    assert res["bandwidth"][0]["bandwidth_cm"] == 6.0
    for name in ("closed_loop_models.csv", "closed_loop_bandwidth.md"):
        assert (tmp_path / name).stat().st_size > 0
    assert (tmp_path / "closed_loop_model_selection.png").stat().st_size > 10_000


# ------------------------------------------------------------------ pushing (planar, pymunk)
def test_pushing_scorer_executes_the_held_out_wrist_angle():
    from asm.lwr_rbf import LWRRBFRegressor as LWR
    from sim.pushing.demonstrator import execute_push, make_env
    from sim.pushing.experiment import _coupling
    from sim.pushing.scoring import PushingScorer, push_figures

    sc = PushingScorer(wrists=(0.7, 0.95, 1.2), n_demos=1, metric=["final_pos_error", "success"])
    X, y, wrist = sc.table()
    assert np.unique(wrist).tolist() == [0.7, 0.95, 1.2] and X.shape[1] == 2
    cv = HeldOutConditions((0.7, 1.2), (0.95,))
    res = cross_validate(LWR(), X, y, cv=cv, scoring=sc)
    # the same push by hand: the model fitted on 0.7 and 1.2 rad, F_des at 0.95 rad,
    # the push taught at 0.95 rad, box 5 cm misplaced, K1 = 3.94
    model = LWR().fit(X[wrist != 0.95], y[wrist != 0.95])
    skill = sc.skills()[0.95]
    run = execute_push(
        make_env("planar", misplacement=0.05, seed=100),
        skill.dmp,
        profile=model.profile([0.95]),
        coupling=_coupling(skill, 3.94, 1.0, 3),
        self_motion=skill.self_motion(),
    )
    fig = push_figures(run, skill)
    assert res["test_final_pos_error"][0] == pytest.approx(-fig["final_pos_error"], abs=1e-12)
    assert res["test_success"][0] == float(fig["success"])
    assert 0.0 < fig["final_pos_error"] < 0.05 and fig["force_rmse"] > 0
    with pytest.raises(ValueError, match="metric: unknown metric 'rmse'"):
        PushingScorer(metric="rmse")
