"""``asm cv LIBRARY --score execution``: closed-loop cross-validation from the command line."""

import json
import math

import jsonschema
import pytest

from sim.cli import main
from sim.cli.json_schema import SCHEMAS
from sim.insertion.demonstrator import record_library


@pytest.fixture(scope="module")
def library_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("lib") / "library.npz"
    record_library("lwr4", "round", depths=(0.16, 0.12, 0.08), seed=0).save(path)
    return path


def test_execution_scores_every_held_out_depth(library_file, capsys):
    argv = ["cv", str(library_file), "--score", "execution", "--model", "lwr,nearest", "--json"]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    jsonschema.validate(doc, SCHEMAS["cv"])
    rows = doc["tables"]["rows"]
    assert sorted({r["held_out_cm"] for r in rows}) == [8.0, 12.0, 16.0]
    inner = [r for r in rows if r["held_out_cm"] == 12.0]
    assert [r["model"] for r in inner] == ["lwr", "nearest"]
    for r in inner:  # the middle depth is inside the library: both models execute there
        assert r["error"] is None and r["success"] == 1 and r["stopped"] == 0
        assert 0.0 < r["rmse_N"] < 5.0 and math.isfinite(r["peak_force_N"])
        assert 0.99 <= r["relative_duration"] < 2.0
    for r in rows:  # an end depth may fail for a model that refuses to extrapolate: named
        assert (r["error"] is None) == (r["rmse_N"] is not None)
        assert (r["stop_reason"] is None) == (r["success"] in (1, None))  # why not a success
    for s in doc["tables"]["summary"]:  # the successes apart from the failures
        assert s["succeeded"] + s["failed"] == s["n"]


def test_execution_needs_a_simulated_library(capsys):
    assert main(["cv", "--score", "execution"]) == 2
    assert "--score execution" in capsys.readouterr().err


def _raw(depth, rmse, success, stop="", error=None):
    return {
        "model": "lwr",
        "held_out_cm": depth,
        "force_rmse_N": rmse,
        "relative_duration": float("nan") if stop else 1.0,
        "peak_force_N": 10.0,
        "success": success,
        "stop_reason": stop,
        "error": error,
    }


def test_failed_executions_are_named_and_kept_out_of_the_mean():
    from sim.cli.cv import cv_text, execution_row, execution_summary

    rows = [
        execution_row(_raw(4.0, 25.0, False, "timeout")),
        execution_row(_raw(10.0, 0.3, True)),
        execution_row(_raw(12.0, 0.5, True)),
        execution_row(_raw(16.0, 0.4, False)),  # finished, short of the bottom
        execution_row({**_raw(14.0, None, None), "error": "cannot extrapolate"}),
    ]
    assert [r["stop_reason"] for r in rows] == [
        "timeout",
        None,
        None,
        "short of the target depth",
        None,
    ]
    assert rows[0]["relative_duration"] is None  # NaN is never printed or sent as a number
    (s,) = execution_summary(rows)
    assert s["rmse_N_mean"] == pytest.approx(0.4)  # (0.3 + 0.5) / 2: the successes only
    assert (s["n"], s["succeeded"], s["failed"]) == (5, 2, 3)
    assert s["rmse_N_mean_failed"] == pytest.approx((25.0 + 0.4) / 2)
    mean = cv_text(rows, [s], execution=True)[-1]
    assert mean["held_out_cm"] == "mean" and mean["rmse_N"] == pytest.approx(0.4)
    assert mean["stop_reason"] == "mean of 2 successful of 5; 3 failed"


@pytest.mark.slow
def test_two_jobs_execute_the_same(library_file, capsys):
    argv = ["cv", str(library_file), "--score", "execution", "--model", "lwr", "--json"]
    rows = []
    for jobs in ("1", "2"):  # one task per (model, held-out depth) on worker processes
        assert main([*argv, "--jobs", jobs]) == 0
        rows.append(json.loads(capsys.readouterr().out)["tables"]["rows"])
    one, two = rows
    assert [r["held_out_cm"] for r in two] == [r["held_out_cm"] for r in one]
    for a, b in zip(one, two, strict=True):
        assert (a["success"], a["stop_reason"]) == (b["success"], b["stop_reason"])
        # a worker process and this one differ in the last bits (not traced; joblib limits a
        # worker's BLAS threads, one candidate), which a failed (jammed, timed-out) contact
        # amplifies (seen: 1e-4 relative); a successful execution stays within 1 mN
        if a["success"] == 1:
            assert b["rmse_N"] == pytest.approx(a["rmse_N"], abs=1e-3)


def test_the_physics_option_reaches_the_scorer_and_its_executions(library_file, monkeypatch):
    import sim.insertion.scoring as scoring
    from sim.insertion.plates import LAB, PhysicsInsertionEnv, make_env

    made = []
    real = scoring.InsertionScorer

    def spy(**kwargs):
        made.append(real(**kwargs))
        return made[-1]

    monkeypatch.setattr(scoring, "InsertionScorer", spy)
    argv = ["cv", str(library_file), "--score", "execution", "--model", "lwr", "--quiet"]
    assert main([*argv, "--physics", "lab"]) == 0
    assert made[-1].physics == "lab"
    cfg = made[-1].executor().cfg  # what every execution is built with (sim.insertion.runs)
    assert cfg.physics == LAB
    assert isinstance(make_env("lwr4", "round", 0.12, 0, cfg.physics), PhysicsInsertionEnv)
    # the default: the plain bore, the physics of asm demo's library
    made.clear()
    assert main(argv) == 0
    assert made[-1].physics is None and made[-1].executor().cfg.physics is None
