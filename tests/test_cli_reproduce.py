"""``asm reproduce``: prints the observation table; --json is one schema-valid document."""

import json
import math

import jsonschema
import pytest

import sim.reproduce
from sim.cli import main
from sim.cli.json_schema import SCHEMAS
from sim.reproduce.criteria import ObservationRow


@pytest.fixture
def fake_rows(monkeypatch):
    """run_reproduce replaced by a recorder returning two hand-made rows (one red, one green)."""
    calls = []

    def fake(*, seeds, n_jobs, quick, out, quiet, physics, recording):
        calls.append(
            {
                "seeds": seeds,
                "n_jobs": n_jobs,
                "quick": quick,
                "quiet": quiet,
                "physics": physics,
                "recording": recording,
            }
        )
        return [
            ObservationRow(
                "K1",
                "Kramberger et al. 2016",
                "Figs. 7, 9",
                "o",
                "m",
                0.9,
                0.2,
                "c",
                False,
                {"per_setup": [0.5, 0.9, 0.9]},
            ),
            ObservationRow("G5", "Girgin and Ugur", "Fig. 6", "o", "m", 0.4, math.nan, "c", True),
        ]

    monkeypatch.setattr(sim.reproduce, "run_reproduce", fake)
    return calls


def test_reproduce_prints_the_table(tmp_path, capsys, fake_rows):
    assert main(["reproduce", "--seeds", "3", "--jobs", "2", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "| K1 |" in out and "| G5 |" in out
    assert fake_rows == [
        {
            "seeds": 3,
            "n_jobs": 2,
            "quick": False,
            "quiet": False,
            "physics": "lab",
            "recording": None,  # --recording paper: the paper's per robot
        }
    ]
    assert json.loads((tmp_path / "manifest.json").read_text())["command"] == "reproduce"


def test_reproduce_json_is_one_valid_document(tmp_path, capsys, fake_rows):
    assert main(["reproduce", "--quick", "--out", str(tmp_path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    jsonschema.validate(doc, SCHEMAS["reproduce"])
    rows = doc["tables"]["rows"]
    assert [r["id"] for r in rows] == ["K1", "G5"]
    assert rows[0]["reproduced"] is False and rows[0]["value"] == 0.9
    assert rows[1]["spread"] is None  # a non-finite spread is null, never a string
    assert fake_rows[0]["quiet"] is True and fake_rows[0]["quick"] is True


def test_reproduce_physics_option_reaches_the_run(tmp_path, fake_rows):
    assert main(["reproduce", "--physics", "bore", "--out", str(tmp_path), "--quiet"]) == 0
    assert fake_rows[0]["physics"] == "bore"


@pytest.mark.parametrize(
    ("value", "expected"), [("paper", None), ("replayed", "replayed"), ("guided", "guided")]
)
def test_reproduce_recording_option_reaches_the_run(tmp_path, fake_rows, value, expected):
    assert main(["reproduce", "--recording", value, "--out", str(tmp_path), "--quiet"]) == 0
    assert fake_rows[0]["recording"] == expected


def test_reproduce_rejects_bad_seeds(capsys, fake_rows):
    assert main(["reproduce", "--seeds", "0"]) == 2
    assert "--seeds" in capsys.readouterr().err
    assert fake_rows == []


@pytest.mark.parametrize(
    ("argv", "seeds", "quick"),
    [
        ([], 5, False),
        (["--quick"], 1, True),  # as its help says: one seed
        (["--quick", "--seeds", "3"], 3, True),
        (["--seeds", "2"], 2, False),
    ],
)
def test_quick_runs_one_seed_unless_seeds_is_given(tmp_path, fake_rows, argv, seeds, quick):
    assert main(["reproduce", *argv, "--out", str(tmp_path), "--quiet"]) == 0
    assert (fake_rows[0]["seeds"], fake_rows[0]["quick"]) == (seeds, quick)


def test_quick_help_and_seeds_help_agree(capsys):
    assert main(["reproduce", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "default 5, 1 with --quick" in text and "1 seed unless --seeds is given" in text
