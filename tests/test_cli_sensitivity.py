"""``asm sensitivity``: one command runs both studies with the given seeds and jobs."""

import json

import jsonschema

import sim.insertion.sensitivity as ins
import sim.pushing.sensitivity as push
from sim.cli import main
from sim.cli.json_schema import SCHEMAS

quiets: list[bool] = []


def _fakes(monkeypatch):
    calls = []
    quiets.clear()

    def fake_ins(params, seeds, n_jobs, out, recording=None, quiet=True, **protocol):
        calls.append(("insertion", params, seeds, n_jobs, protocol))
        quiets.append(quiet)
        # --recording reaches it (None: paper)
        assert recording in (None, "replayed", "replayed_wrist", "guided")
        return [], [{"parameter": "variability", "value": 0.5, "K1_mean": 0.63, "K1_ok": 0}]

    def fake_push(params, seeds, n_jobs, out):
        calls.append(("pushing", params, seeds, n_jobs))
        return {"runs": [], "summary": [{"parameter": "mu_table", "value": 0.25, "G1": 0.0}]}

    monkeypatch.setattr(ins, "run_insertion_sensitivity", fake_ins)
    monkeypatch.setattr(push, "run_pushing_sensitivity", fake_push)
    return calls


def test_both_studies_run_with_the_options(tmp_path, capsys, monkeypatch):
    calls = _fakes(monkeypatch)
    argv = ["sensitivity", "--seeds", "3", "--jobs", "2", "--out", str(tmp_path), "--json"]
    assert main(argv) == 0
    # the insertion study on the full protocol (its defaults: no depths passed)
    assert calls == [("insertion", None, 3, 2, {}), ("pushing", None, 3, 2)]
    doc = json.loads(capsys.readouterr().out)
    jsonschema.validate(doc, SCHEMAS["sensitivity"])
    assert [r["experiment"] for r in doc["tables"]["rows"]] == ["insertion", "pushing"]


def test_quick_and_one_experiment(tmp_path, monkeypatch, capsys):
    calls = _fakes(monkeypatch)
    assert main(["sensitivity", "--experiment", "pushing", "--quick", "--out", str(tmp_path)]) == 0
    assert calls == [("pushing", {"rated_deflection": (0.05, 0.2)}, 5, 1)]
    assert "mu_table" in capsys.readouterr().out


def test_quick_insertion_runs_the_reduced_protocol(tmp_path, monkeypatch):
    calls = _fakes(monkeypatch)
    argv = ["sensitivity", "--experiment", "insertion", "--quick", "--out", str(tmp_path)]
    assert main(argv) == 0
    ((_, params, seeds, _, protocol),) = calls
    assert params == {"variability": (0.5, 2.0)} and seeds == 5
    assert protocol == ins.QUICK_PROTOCOL
    assert protocol == {"library_depths": (0.16, 0.12, 0.08), "eval_depths": (0.13,)}


def test_unknown_experiment_is_named(capsys, monkeypatch):
    calls = _fakes(monkeypatch)
    assert main(["sensitivity", "--experiment", "stacking"]) == 2
    assert "--experiment" in capsys.readouterr().err
    assert calls == []


def test_progress_is_printed_from_the_start(tmp_path, monkeypatch, capsys):
    calls = _fakes(monkeypatch)
    assert main(["sensitivity", "--experiment", "insertion", "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err
    assert calls and quiets == [False]  # the runs count up as they finish
    started, done = err.index("insertion study started"), err.index("insertion study done in")
    assert started < done


def test_no_progress_with_json(tmp_path, monkeypatch, capsys):
    _fakes(monkeypatch)
    argv = ["sensitivity", "--experiment", "insertion", "--out", str(tmp_path), "--json"]
    assert main(argv) == 0
    assert quiets == [True] and "study started" not in capsys.readouterr().err
