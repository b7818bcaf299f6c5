"""``asm cv``: the paper's split on the demo's library, and one model's failure kept to its rows."""

import json

import numpy as np
import pytest

from asm.data import DemonstrationLibrary
from asm.model_selection import PAPER_EVALUATION_DEPTHS, PAPER_LIBRARY_DEPTHS
from asm.synthetic import make_insertion_like_library
from sim.cli import main
from sim.cli.cv import cli_advice, cv_summary


def _library(tmp_path, depths) -> str:
    X, y, _ = make_insertion_like_library(depths, n_samples=60, noise=0.1, random_state=0)
    path = tmp_path / "lib.npz"
    DemonstrationLibrary.from_table(X, y, ["depth"]).save(path)
    return str(path)


def test_paper_split_on_a_library_with_all_thirteen_depths(tmp_path, capsys):
    path = _library(tmp_path, np.r_[PAPER_LIBRARY_DEPTHS, PAPER_EVALUATION_DEPTHS])
    assert main(["cv", path, "--cv", "paper", "--model", "lwr,nearest", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["tables"]["rows"]
    for model in ("lwr", "nearest"):
        held = sorted(r["held_out_cm"] for r in rows if r["model"] == model and r["rmse_N"])
        assert held == [5.0, 7.0, 9.0, 11.0, 13.0, 15.0]  # the test depths, never the library's


def test_paper_split_names_what_the_library_lacks(tmp_path, capsys):
    path = _library(tmp_path, PAPER_LIBRARY_DEPTHS)  # the even depths only
    assert main(["cv", path, "--cv", "paper"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "the library has depths [4, 6, 8, 10, 12, 14, 16] cm" in err
    assert "--cv paper needs the test depths [15, 13, 11, 9, 7, 5] cm" in err


def test_a_failing_model_fills_its_own_rows_and_the_others_run(tmp_path, capsys):
    """interp-gmr refuses to extrapolate: left-out end depths fail, the interior and lwr run."""
    path = _library(tmp_path, (0.16, 0.14, 0.12, 0.10))
    argv = ["cv", path, "--model", "interp-gmr,lwr", "--set", "n_states=3", "--json"]
    assert main(argv) == 0
    tables = json.loads(capsys.readouterr().out)["tables"]
    rows, summary = tables["rows"], {r["model"]: r for r in tables["summary"]}
    gmr = {r["held_out_cm"]: r for r in rows if r["model"] == "interp-gmr"}
    assert {k for k, r in gmr.items() if r["error"]} == {10.0, 16.0}
    assert all(gmr[k]["rmse_N"] is None for k in (10.0, 16.0))
    assert "--set out_of_range=clamp" in gmr[10.0]["error"]
    assert "out_of_range='clamp'" not in gmr[10.0]["error"]
    assert np.isfinite([gmr[12.0]["rmse_N"], gmr[14.0]["rmse_N"]]).all()
    scored = [gmr[12.0], gmr[14.0]]
    assert summary["interp-gmr"] == {
        "model": "interp-gmr",
        "rmse_N_mean": pytest.approx(np.mean([r["rmse_N"] for r in scored])),
        "rmse_torque_Nm_mean": pytest.approx(np.mean([r["rmse_torque_Nm"] for r in scored])),
        "rmse_mixed_units_mean": pytest.approx(np.mean([r["rmse_mixed_units"] for r in scored])),
        "n": 4,
        "failed": 2,
    }
    lwr = [r for r in rows if r["model"] == "lwr"]
    assert len(lwr) == 4 and all(r["error"] is None and r["rmse_N"] > 0 for r in lwr)
    assert summary["lwr"]["failed"] == 0


def test_the_text_table_names_the_failure_and_the_mean(tmp_path, capsys):
    path = _library(tmp_path, (0.16, 0.14, 0.12, 0.10))
    assert main(["cv", path, "--model", "interp-gmr", "--set", "n_states=3"]) == 0
    out = capsys.readouterr().out
    assert "give --set out_of_range=clamp" in out
    assert "failed on 2 of 4 conditions" in out


def test_the_advice_is_in_the_command_lines_spelling():
    text = "outside the range; pass out_of_range='clamp' to use the nearest end"
    assert (
        cli_advice(text)
        == "outside the range; give --set out_of_range=clamp to use the nearest end"
    )


def test_the_demo_library_holds_the_evaluation_depths_by_default(monkeypatch, tmp_path):
    from sim.demos import pipeline

    seen = {}

    def fake_record(depths, heldout, seed, n_jobs, quiet):
        seen["depths"], seen["heldout"] = depths, heldout
        raise RuntimeError("stop here")

    monkeypatch.setattr(pipeline, "_record", fake_record)
    with pytest.raises(RuntimeError, match="stop here"):
        pipeline.run(tmp_path, quiet=True)
    assert np.allclose(seen["depths"], PAPER_LIBRARY_DEPTHS)
    assert np.allclose(seen["heldout"], PAPER_EVALUATION_DEPTHS)


def test_a_library_over_another_parameter_keeps_its_name_and_unit(tmp_path, capsys):
    X, y, _ = make_insertion_like_library((0.3, 0.5, 0.7, 0.9), n_samples=60, random_state=0)
    path = tmp_path / "wrist.npz"
    DemonstrationLibrary.from_table(X, y, ["wrist"]).save(path)
    assert main(["cv", str(path), "--model", "lwr", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["tables"]["rows"]
    assert [r["held_out_wrist"] for r in rows] == [0.3, 0.5, 0.7, 0.9]  # as given, no cm
    assert main(["cv", str(path), "--cv", "paper"]) == 2
    assert "--cv paper: splits hole depths; the library's parameter is 'wrist'" in (
        capsys.readouterr().err
    )


def test_forces_and_torques_are_scored_apart_and_per_channel_on_request(tmp_path, capsys):
    import jsonschema

    from asm.registry import make_model
    from sim.cli.json_schema import SCHEMAS

    depths = (0.16, 0.14, 0.12, 0.10)
    path = _library(tmp_path, depths)
    assert main(["cv", path, "--model", "lwr", "--per-channel", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    jsonschema.validate(doc, SCHEMAS["cv"])  # the current schema takes the new columns
    rows = {r["held_out_cm"]: r for r in doc["tables"]["rows"]}
    # by hand: fit on the other depths, predict the held-out one
    lib = DemonstrationLibrary.load(path)
    X, y, g = lib.to_table()
    for cond in (12.0, 14.0):
        test = np.isclose(g, cond / 100)
        model = make_model("lwr").fit(X[~test], y[~test])
        d = model.predict(X[test]) - y[test]
        r = rows[cond]
        assert r["rmse_N"] == pytest.approx(np.sqrt(np.mean(d[:, :3] ** 2)), rel=1e-9)
        assert r["rmse_torque_Nm"] == pytest.approx(np.sqrt(np.mean(d[:, 3:] ** 2)), rel=1e-9)
        assert r["rmse_mixed_units"] == pytest.approx(np.sqrt(np.mean(d**2)), rel=1e-9)
        for i, name in enumerate(("Fx_N", "Fy_N", "Fz_N", "Mx_Nm", "My_Nm", "Mz_Nm")):
            assert r[f"rmse_{name}"] == pytest.approx(np.sqrt(np.mean(d[:, i] ** 2)), rel=1e-9)
    summary = doc["tables"]["summary"][0]
    assert summary["rmse_N_mean"] == pytest.approx(np.mean([r["rmse_N"] for r in rows.values()]))
    # without --per-channel: the three figures only
    assert main(["cv", path, "--model", "lwr", "--json"]) == 0
    row = json.loads(capsys.readouterr().out)["tables"]["rows"][0]
    assert set(row) == {
        "model",
        "held_out_cm",
        "rmse_N",
        "rmse_torque_Nm",
        "rmse_mixed_units",
        "error",
    }


def test_the_summary_means_torques_and_mixed_units_by_hand(tmp_path, capsys):
    """The summary's torque and mixed-unit means: leave each depth out, fit, predict, average."""
    import jsonschema

    from asm.registry import make_model
    from sim.cli.json_schema import SCHEMAS

    path = _library(tmp_path, (0.16, 0.14, 0.12, 0.10))
    assert main(["cv", path, "--model", "lwr", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    jsonschema.validate(doc, SCHEMAS["cv"])
    X, y, g = DemonstrationLibrary.load(path).to_table()
    torque, mixed = [], []
    for depth in (0.10, 0.12, 0.14, 0.16):
        test = np.isclose(g, depth)
        d = make_model("lwr").fit(X[~test], y[~test]).predict(X[test]) - y[test]
        torque.append(np.sqrt(np.mean(d[:, 3:] ** 2)))  # Mx, My, Mz (N m)
        mixed.append(np.sqrt(np.mean(d**2)))  # all six channels, N and N m together
    (summary,) = doc["tables"]["summary"]
    assert summary["rmse_torque_Nm_mean"] == pytest.approx(np.mean(torque), rel=1e-9)
    assert summary["rmse_mixed_units_mean"] == pytest.approx(np.mean(mixed), rel=1e-9)
    assert summary["rmse_torque_Nm_mean"] != pytest.approx(summary["rmse_mixed_units_mean"])


def test_the_summary_leaves_out_missing_scores_and_is_null_without_any():
    rows = [
        {"model": "a", "rmse_N": 1.0, "rmse_torque_Nm": 0.2, "rmse_mixed_units": 0.8},
        {"model": "a", "rmse_N": 3.0, "rmse_torque_Nm": 0.4, "rmse_mixed_units": 2.0},
        {"model": "a", "rmse_N": None, "rmse_torque_Nm": None, "rmse_mixed_units": None,
         "error": "failed"},
        {"model": "b", "rmse_N": 2.0, "error": None},  # an execution score: force only
    ]  # fmt: skip
    a, b = cv_summary(rows)
    assert a == {
        "model": "a",
        "rmse_N_mean": 2.0,
        "rmse_torque_Nm_mean": pytest.approx(0.3),
        "rmse_mixed_units_mean": pytest.approx(1.4),
        "n": 3,
        "failed": 1,
    }
    assert b["rmse_N_mean"] == 2.0
    assert b["rmse_torque_Nm_mean"] is None and b["rmse_mixed_units_mean"] is None
