"""The insertion sensitivity study: the table statistics on hand-made rows (known answers),
argument checks, and a small real run returning rows with the documented fields."""

import math

import pytest

from sim.insertion.sensitivity import (
    BASE,
    CRITERIA,
    RUN_FIELDS,
    SUMMARY_FIELDS,
    _passes,
    _summarize,
    run_insertion_sensitivity,
)


def test_summary_mean_std_and_criteria_known_answers():
    runs = [
        {
            "param": "variability",
            "value": 1.0,
            "seed": s,
            "K1": k1,
            "K2": 0.7,
            "K3": k3,
            "K4": 0.0,
            "error": "",
        }
        for s, (k1, k3) in enumerate([(0.4, 1.0), (0.6, 1.2), (0.5, 1.4)])
    ]
    runs.append(
        {
            "param": "variability",
            "value": 1.0,
            "seed": 3,
            "K1": math.nan,
            "K2": math.nan,
            "K3": math.nan,
            "K4": math.nan,
            "error": "RuntimeError: x",
        }
    )
    (row,) = _summarize(runs)
    assert row["n_seeds"] == 4 and row["n_failed"] == 1
    assert row["K1_mean"] == pytest.approx(0.5)
    assert row["K1_std"] == pytest.approx(0.1)
    assert row["K1_passes"] is True  # 0.5 <= 0.5
    assert row["K2_passes"] is True
    assert row["K3_mean"] == pytest.approx(1.2) and row["K3_passes"] is True
    assert row["K4_passes"] is False
    assert set(SUMMARY_FIELDS) <= set(row)
    assert _passes("K3", 1.09) is False and _passes("K1", math.nan) is False
    assert set(CRITERIA) == {"K1", "K2", "K3", "K4"}


def test_arguments_are_checked_before_any_run():
    with pytest.raises(ValueError, match="params"):
        run_insertion_sensitivity({"no_such_field": (1.0,)}, seeds=1)
    with pytest.raises(ValueError, match="seeds"):
        run_insertion_sensitivity({"variability": (1.0,)}, seeds=0)
    with pytest.raises(ValueError, match="variability"):
        run_insertion_sensitivity({"variability": (-1.0,)}, seeds=1)


def test_small_run_returns_documented_rows(tmp_path):
    runs, table = run_insertion_sensitivity(
        {"variability": (1.0,), "friction_where": (0.5,)},
        seeds=1,
        n_jobs=1,
        out=tmp_path,
        robots_pegs=(("lwr4", "round"),),
        library_depths=(0.06, 0.04),
        eval_depths=(0.05,),
    )
    # the two points are the base point: one run, two rows
    assert len(runs) == 2 and len(table) == 2
    assert runs[0]["wall_s"] == runs[1]["wall_s"]
    for r in runs:
        assert set(RUN_FIELDS) - {
            "stops_lwr_ur5",
            "n_nearest_ur5",
            "peak_force_nearest_ur5_N",
        } <= set(r)
        assert r["error"] == "", r["error"]
        assert r["recording"] == "paper"  # recording=None: the paper's per robot
        assert math.isfinite(r["K1"]) and r["K1"] > 0
        assert math.isfinite(r["K2"]) and r["K2"] > 0
        assert math.isnan(r["K4"])  # no UR5 setup
    assert table[0]["n_seeds"] == 1
    for stem in (
        "insertion_sensitivity_runs.csv",
        "insertion_sensitivity_table.md",
        "insertion_sensitivity_K1.png",
        "insertion_sensitivity_K4.png",
    ):
        assert (tmp_path / stem).exists()
    assert BASE.fixture == "plates" and BASE.teacher == "reactive"


def test_experiment_physics_option_default_is_none():
    from sim.insertion.experiment import _physics
    from sim.insertion.plates import PhysicsOptions

    assert _physics(None) is None
    assert _physics(PhysicsOptions()) is None  # the default runs stay untouched
    assert _physics({"fixture": "plates"}) == PhysicsOptions(fixture="plates")
    with pytest.raises(ValueError, match="fixture"):
        _physics({"fixture": "pipe"})


def test_recording_is_swept_like_a_physics_option(tmp_path):
    """``"recording"`` is a parameter of its own: ``None`` (the paper's) is the base point
    and runs once with every other panel's base value; a bad value is named before any run."""
    from sim.insertion.sensitivity import DEFAULT_SWEEP, RECORDING_PARAM

    assert RECORDING_PARAM in DEFAULT_SWEEP and DEFAULT_SWEEP[RECORDING_PARAM][0] is None
    for p in ("landing_speed", "press_time", "bottom_timeconst", "command_latency_s"):
        assert p in DEFAULT_SWEEP
    with pytest.raises(ValueError, match="recording"):
        run_insertion_sensitivity({"recording": ("taped",)}, seeds=1)
    runs, _ = run_insertion_sensitivity(
        {"recording": (None, "replayed_wrist"), "variability": (1.0,)},
        seeds=1,
        n_jobs=1,
        robots_pegs=(("lwr4", "round"),),
        library_depths=(0.06, 0.04),
        eval_depths=(0.05,),
    )
    by = {(r["param"], r["value"]): r for r in runs}
    base, wrist = by[("recording", None)], by[("recording", "replayed_wrist")]
    assert base["recording"] == "paper" and wrist["recording"] == "replayed_wrist"
    assert by[("variability", 1.0)]["wall_s"] == base["wall_s"]  # one run for the base
    assert wrist["wall_s"] != base["wall_s"]
    for r in (base, wrist):
        assert r["error"] == "", r["error"]
        assert math.isfinite(r["K1_insertion"]) and math.isfinite(r["rmse_lwr_N"])


def test_a_robot_parameter_runs_that_robot_only():
    """The command latency is the UR5's: its points run the UR5 setup only (K1-K3 not
    measured there), and ``None`` values are named in the tables ("paper", "rigid")."""
    from sim.insertion.sensitivity import ROBOT_PARAMS, _cell

    assert ROBOT_PARAMS == {"command_latency_s": "ur5"}
    runs, _ = run_insertion_sensitivity(
        {"command_latency_s": (0.02,)},
        seeds=1,
        n_jobs=1,
        robots_pegs=(("lwr4", "round"), ("ur5", "round")),
        library_depths=(0.06, 0.04),
        eval_depths=(0.05,),
    )
    (r,) = runs
    assert r["error"] == "", r["error"]
    assert math.isnan(r["K1"]) and math.isnan(r["K3"]) and math.isnan(r["rmse_lwr_N"])
    assert math.isfinite(r["K4"]) and r["n_nearest_ur5"] == 1
    assert _cell({"param": "recording", "value": None}, "value") == "paper"
    assert _cell({"param": "grip_stiffness", "value": None}, "value") == "rigid"
