"""Closed-loop model selection for the box push (sim.pushing.model_selection), planar arm."""

import math

import numpy as np
import pytest

from sim.pushing.model_selection import (
    offline_force_rmse,
    pushing_model_selection,
    ranking_agreement,
    selection_model,
)
from sim.pushing.scoring import PushingScorer
from sim.scoring_report import rank

WRISTS = (0.7, 0.95, 1.2)


def test_rank_and_ranking_agreement_known_answers():
    assert rank([0.3, -1.0, 2.0]) == [2, 3, 1]
    assert rank([1.0, math.nan, 0.0]) == [1, 3, 2]  # a failed model (NaN score) ranks last
    # identical rankings: offline errors ascending, closed-loop scores descending
    assert ranking_agreement([0.5, 1.0, 2.0, 4.0], [-0.1, -0.2, -0.3, -0.4]) == pytest.approx(1.0)
    assert ranking_agreement([0.5, 1.0, 2.0], [-3.0, -2.0, -1.0]) == pytest.approx(-1.0)
    # one adjacent swap of three: rho = 1 - 6 * 2 / (3 * 8) = 0.5
    assert ranking_agreement([0.5, 1.0, 2.0], [-0.2, -0.1, -0.3]) == pytest.approx(0.5)
    assert math.isnan(ranking_agreement([1.0, 1.0], [0.0, 1.0]))
    with pytest.raises(ValueError, match="closed_score"):
        ranking_agreement([1.0, 2.0], [1.0])


def test_rho_by_metric_on_hand_made_folds():
    from sim.pushing.model_selection import rho_by_metric

    def fold(seed, model, rmse, err_cm, force):
        return {
            "seed": seed,
            "model": model,
            "rmse_N": rmse,
            "final_pos_error_cm": err_cm,
            "final_yaw_error_deg": 1.0,
            "path_deviation_cm": err_cm,
            "closed_force_rmse_N": force,
            "error": None,
        }

    folds = [
        fold(0, "a", 1.0, 0.5, 4.0),
        fold(0, "b", 2.0, 0.4, 5.0),  # b worse offline, better final error
        fold(0, "c", 3.0, 0.9, 6.0),
        fold(1, "a", 1.0, 0.1, 4.0),
        fold(1, "b", 2.0, 0.2, 5.0),
        fold(1, "c", 3.0, 0.3, 6.0),
    ]
    out = rho_by_metric(folds)
    assert out["closed_force_rmse_N"] == {0: pytest.approx(1.0), 1: pytest.approx(1.0)}
    assert out["final_pos_error_cm"] == {0: pytest.approx(0.5), 1: pytest.approx(1.0)}
    assert math.isnan(out["final_yaw_error_deg"][0])  # a constant figure ranks nothing
    folds[0] = {**folds[0], "error": "failed"}
    assert math.isnan(rho_by_metric(folds)["final_pos_error_cm"][0])


class _Fixed:
    """A force model whose profile is a given callable at every wrist angle."""

    def __init__(self, fn):
        self.fn = fn

    def profile(self, params):
        return self.fn


def test_true_profile_beats_zero_profile_in_closed_loop():
    sc = PushingScorer(wrists=WRISTS, n_demos=1)
    skill = sc.skills()[0.95]
    X = np.array([[0.95, 0.0], [0.95, 1.0]])
    true = sc(_Fixed(skill.profile()), X)
    zeros = sc(_Fixed(lambda s: np.zeros(len(skill.channels))), X)
    # the skill's own force model brings the misplaced box to within 2 cm of the target;
    # an expected force of zero gives no coupling until contact and then pulls back
    assert -0.02 < true <= 0.0
    assert true > zeros


def test_small_selection_matches_the_hand_computation(tmp_path):
    from sklearn.model_selection import cross_val_score

    from asm.model_selection import HeldOutConditions

    names = ("nearest", "lwr")
    res = pushing_model_selection(names, seeds=[0], wrists=WRISTS, n_demos=1, out=tmp_path)
    assert [(r["model"], r["held_out_wrist"]) for r in res["folds"]] == [
        (n, w) for n in names for w in WRISTS
    ]
    assert all(r["error"] is None for r in res["folds"])
    # the LWR fold at 0.95 rad by hand: fitted on 0.7 and 1.2 rad, offline RMSE on the 0.95
    # demonstration, and the closed-loop score of the scorer (K1 calibrated at 0.95 rad)
    base = PushingScorer(wrists=WRISTS, n_demos=1)
    X, y, g = base.table()
    lwr = selection_model("lwr").fit(X[g != 0.95], y[g != 0.95])
    fold = next(r for r in res["folds"] if (r["model"], r["held_out_wrist"]) == ("lwr", 0.95))
    assert fold["rmse_N"] == pytest.approx(
        offline_force_rmse(lwr, X[g == 0.95], y[g == 0.95]), rel=1e-12
    )
    (row,) = [r for r in res["models"] if r["model"] == "lwr"]
    scorer = PushingScorer(wrists=WRISTS, n_demos=1, K1=row["K1"])
    cv = HeldOutConditions((0.7, 1.2), (0.95,))
    (score,) = cross_val_score(selection_model("lwr"), X, y, cv=cv, scoring=scorer)
    assert fold["closed_loop_final_pos_error"] == pytest.approx(score, rel=1e-12)
    assert fold["final_pos_error_cm"] == pytest.approx(-100 * score, rel=1e-12)
    # per model: the mean over the held-out angles, ranks and rho from them
    lwr_folds = [r for r in res["folds"] if r["model"] == "lwr"]
    assert row["offline_logo_rmse_N"] == pytest.approx(np.mean([r["rmse_N"] for r in lwr_folds]))
    rows = res["models"]
    assert sorted(r["rank_offline"] for r in rows) == [1, 2]
    expected = ranking_agreement(
        [r["offline_logo_rmse_N"] for r in rows], [r["closed_loop_final_pos_error"] for r in rows]
    )
    assert res["rho"][0] == pytest.approx(expected) or math.isnan(expected)
    assert set(res["rho_by_metric"]) >= {"final_pos_error_cm", "closed_force_rmse_N"}
    for stem in ("folds", "models", "summary"):
        assert (tmp_path / f"pushing_model_selection_{stem}.csv").stat().st_size > 0
    assert (tmp_path / "pushing_model_selection.png").stat().st_size > 10_000


def test_scorer_takes_the_damped_pseudo_inverse_on_one_channel():
    from sim.pushing.demonstrator import execute_push, make_env
    from sim.pushing.experiment import _coupling
    from sim.pushing.scoring import push_figures

    kw = {"K1": 2.0, "K2": (1.0, 0.0, 0.0), "mapping": "damped_pinv"}
    sc = PushingScorer(wrists=WRISTS, n_demos=1, **kw)
    skill = sc.skills()[0.95]
    score = sc(_Fixed(skill.profile()), np.array([[0.95, 0.0]]))
    run = execute_push(
        make_env("planar", misplacement=0.05, seed=100),
        skill.dmp,
        profile=skill.profile(),
        coupling=_coupling(skill, 2.0, (1.0, 0.0, 0.0), 3, "damped_pinv"),
        self_motion=skill.self_motion(),
    )
    assert score == pytest.approx(-push_figures(run, skill)["final_pos_error"], rel=1e-12)
    with pytest.raises(ValueError, match="mapping"):
        PushingScorer(mapping="pinv")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"models": ("lwr",)}, "models"),
        ({"models": ("lwr", "kriging")}, "name"),
        ({"metric": "rmse"}, "metric"),
        ({"env": "mars"}, "env"),
        ({"wrists": (0.7, 1.2)}, "wrists"),
        ({"seeds": []}, "seeds"),
        ({"coupling": {"mapping": "pinv"}}, "mapping"),
        ({"coupling": {"K2": (1.0, -1.0, 0.0)}}, "K2"),
    ],
)
def test_bad_arguments_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        pushing_model_selection(**kwargs)
