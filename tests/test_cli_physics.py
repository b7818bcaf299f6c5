"""``--physics`` and ``--grow`` reach the experiments (recorders stand in for the runs)."""

import pytest

import sim.insertion.experiment as insertion
import sim.insertion.growth as growth
import sim.pushing.experiment as pushing
from sim.cli import main
from sim.insertion.plates import LAB, PRESETS, PhysicsOptions


def test_insertion_lab_physics_and_grow(tmp_path, monkeypatch):
    calls = {}
    monkeypatch.setattr(
        insertion, "run_insertion_experiment", lambda **kw: calls.setdefault("ins", kw) and []
    )
    monkeypatch.setattr(growth, "run_growth", lambda **kw: calls.setdefault("grow", kw) or {})
    argv = ["insertion", "--physics", "lab", "--grow", "--quick", "--out", str(tmp_path)]
    assert main([*argv, "--quiet"]) == 0
    assert calls["ins"]["physics"] == "lab"
    assert PhysicsOptions.coerce("lab") == PhysicsOptions(fixture="plates", teacher="reactive")
    assert calls["grow"]["seeds"] == 1 and calls["grow"]["out"].name == "growth"


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        ([], "lab"),
        (["--physics", "bore"], "bore"),
        (["--physics", "lab_aluminium"], "lab_aluminium"),
    ],
)
def test_insertion_physics_default_is_the_lab_and_bore_is_an_option(
    tmp_path, monkeypatch, argv, expected
):
    calls = {}
    monkeypatch.setattr(
        insertion, "run_insertion_experiment", lambda **kw: calls.setdefault("ins", kw) and []
    )
    assert main(["insertion", *argv, "--quick", "--out", str(tmp_path), "--quiet"]) == 0
    assert calls["ins"]["physics"] == expected


@pytest.mark.parametrize(
    ("argv", "expected"),
    [([], None), (["--recording", "paper"], None), (["--recording", "guided"], "guided")],
)
def test_insertion_recording_reaches_the_experiment_and_the_growth(
    tmp_path, monkeypatch, argv, expected
):
    calls = {}
    monkeypatch.setattr(
        insertion, "run_insertion_experiment", lambda **kw: calls.setdefault("ins", kw) and []
    )
    monkeypatch.setattr(growth, "run_growth", lambda **kw: calls.setdefault("grow", kw) or {})
    argv = ["insertion", *argv, "--grow", "--quick", "--out", str(tmp_path), "--quiet"]
    assert main(argv) == 0
    # None: the paper's per robot (replayed LWR-4, guided UR5), sim.insertion.replay
    assert calls["ins"]["recording"] == expected
    assert calls["grow"]["recording"] == expected


def test_sensitivity_recording_reaches_the_study(tmp_path, monkeypatch):
    import sim.insertion.sensitivity as sens

    calls = []

    def fake(params, seeds, n_jobs, out, **kw):
        calls.append(kw)
        return [], [{"param": "variability", "value": 0.5}]

    monkeypatch.setattr(sens, "run_insertion_sensitivity", fake)
    argv = ["sensitivity", "--experiment", "insertion", "--recording", "replayed", "--quick"]
    assert main([*argv, "--out", str(tmp_path), "--quiet"]) == 0
    # --quiet: no progress; --quick: the reduced protocol
    assert calls == [{"recording": "replayed", "quiet": True, **sens.QUICK_PROTOCOL}]


def test_physics_presets_and_the_experiment_default():
    import inspect

    assert inspect.signature(insertion.run_insertion_experiment).parameters["physics"].default == (
        "lab"
    )
    assert PhysicsOptions.coerce("bore") == PhysicsOptions() == PhysicsOptions.coerce(None)
    assert insertion._physics("bore") is None  # the plain bore runs the building blocks as they are
    assert insertion._physics("lab") == PRESETS["lab"] == LAB
    with pytest.raises(ValueError, match="physics: expected one of"):
        PhysicsOptions.coerce("moon")


def test_pushing_as_built_needs_baxter(tmp_path, monkeypatch, capsys):
    calls = []
    monkeypatch.setattr(pushing, "run_pushing_experiment", lambda *a, **kw: calls.append(kw))
    assert main(["pushing", "--physics", "as_built", "--out", str(tmp_path)]) == 2
    assert "--physics" in capsys.readouterr().err and calls == []


def test_pushing_as_built_reaches_the_experiment(tmp_path, monkeypatch):
    calls = []

    def recorder(*args, **kwargs):
        calls.append(kwargs)
        raise ValueError("recorded")  # stop here: the call's arguments are what is tested

    monkeypatch.setattr(pushing, "run_pushing_experiment", recorder)
    argv = ["pushing", "--env", "baxter", "--physics", "as_built", "--out", str(tmp_path)]
    assert main(argv) == 2
    assert calls[0]["physics"] == "as_built" and calls[0]["env"] == "baxter"


def test_the_aluminium_preset_differs_from_the_lab_in_its_plates_only():
    from dataclasses import fields

    lab, alu = PhysicsOptions.coerce("lab"), PhysicsOptions.coerce("lab_aluminium")
    names = [f.name for f in fields(PhysicsOptions)]
    differ = [n for n in names if getattr(lab, n) != getattr(alu, n)]
    assert differ == ["plate_material"] and alu.plate_material == "aluminium"
