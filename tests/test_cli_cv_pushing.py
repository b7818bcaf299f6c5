"""``asm cv --task pushing``: leave one wrist angle out over taught pushes, offline or executed."""

import json

import jsonschema
import numpy as np
import pytest

from sim.cli import main
from sim.cli.json_schema import SCHEMAS

ARGS = ["cv", "--task", "pushing", "--wrists", "0.7,0.95,1.2", "--demos", "1", "--json"]


def _doc(capsys, argv):
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    jsonschema.validate(doc, SCHEMAS["cv"])
    return doc["tables"]["rows"]


@pytest.mark.slow
def test_offline_and_executed_pushing_cv(capsys):
    from sim.pushing.model_selection import offline_force_rmse, selection_model, selection_scorer

    offline = _doc(capsys, [*ARGS, "--model", "lwr"])
    assert [r["held_out_wrist"] for r in offline] == [0.7, 0.95, 1.2]
    rows = _doc(capsys, [*ARGS, "--model", "lwr,nearest", "--score", "execution"])
    assert [(r["model"], r["held_out_wrist"]) for r in rows] == [
        (m, w) for m in ("lwr", "nearest") for w in (0.7, 0.95, 1.2)
    ]
    for r in rows:  # every push ran: figures in their units, no failure
        assert r["error"] is None and r["rmse_N"] > 0 and r["stopped"] in (0, 1)
        assert 0.0 <= r["final_pos_error_cm"] < 20.0 and r["success"] in (0, 1)
    # the offline column is the force (Fx, Fy) RMSE of the model fitted on the other angles
    _, X, y, g = selection_scorer("planar", (0.7, 0.95, 1.2), seed=0, n_demos=1)
    lwr = selection_model("lwr").fit(X[g != 0.95], y[g != 0.95])
    expected = offline_force_rmse(lwr, X[g == 0.95], y[g == 0.95])
    assert rows[1]["offline_rmse_N"] == pytest.approx(expected, rel=1e-12)
    # `--score offline`: the forces (Fx, Fy) in rmse_N, the torque (Mz) apart, and all three
    # channels together only under rmse_mixed_units (per component, not the force norm)
    d = lwr.predict(X[g == 0.95]) - y[g == 0.95]
    assert y.shape[1] == 3
    assert offline[1]["rmse_N"] == pytest.approx(np.sqrt(np.mean(d[:, :2] ** 2)), rel=1e-9)
    assert offline[1]["rmse_torque_Nm"] == pytest.approx(np.sqrt(np.mean(d[:, 2] ** 2)), rel=1e-9)
    assert offline[1]["rmse_mixed_units"] == pytest.approx(np.sqrt(np.mean(d**2)), rel=1e-9)
    assert expected == pytest.approx(np.sqrt(2.0) * offline[1]["rmse_N"], rel=1e-9)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["some_library.npz"], "give no LIBRARY"),
        (["--cv", "paper"], "--cv paper"),
        (["--wrists", "0.7,1.2"], "--wrists"),
    ],
)
def test_pushing_cv_refuses_what_does_not_fit(capsys, extra, message):
    assert main(["cv", "--task", "pushing", *extra]) == 2
    assert message in capsys.readouterr().err


@pytest.mark.slow
def test_executed_pushing_cv_on_two_jobs_is_the_same(capsys):
    argv = [*ARGS, "--model", "lwr", "--score", "execution"]
    one = _doc(capsys, argv)
    two = _doc(capsys, [*argv, "--jobs", "2"])  # one task per (model, held-out angle)
    assert [r["held_out_wrist"] for r in two] == [r["held_out_wrist"] for r in one]
    for a, b in zip(one, two, strict=True):  # the same pushes, in worker processes
        assert b["rmse_N"] == pytest.approx(a["rmse_N"], rel=1e-9)
        assert b["final_pos_error_cm"] == pytest.approx(a["final_pos_error_cm"], rel=1e-9)
