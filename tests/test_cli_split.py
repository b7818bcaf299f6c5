"""``asm split``: a long log cut into trials from the command line (the same cuts as the API)."""

import json

import jsonschema
import numpy as np
import pytest

from asm.data import DemonstrationLibrary
from asm.preprocessing import split_trials
from sim.cli import main
from sim.cli.json_schema import SCHEMAS
from tests.test_trials import TRIALS, _log


@pytest.fixture
def log_file(tmp_path):
    path = tmp_path / "log.npz"
    _log().save(path)
    return path


def test_three_trials_with_transients_are_cut_as_the_api_cuts_them(log_file, tmp_path, capsys):
    out = tmp_path / "trials.npz"
    argv = ["split", str(log_file), "--out", str(out), "--contact", "7.5", "--release", "7.5"]
    assert main([*argv, "--params", "depth=0.04,0.06,0.08", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    jsonschema.validate(doc, SCHEMAS["split"])
    library = DemonstrationLibrary.load(out)
    assert len(library) == len(doc["tables"]["rows"]) == 3
    api = split_trials(_log(), contact=7.5, release=7.5)
    for got, want, depth, (a, b) in zip(library, api, (0.04, 0.06, 0.08), TRIALS, strict=True):
        np.testing.assert_array_equal(got.wrench, want.wrench)
        assert got.params["depth"] == depth
        step = got.metadata["preprocessing"][-1]
        one_sample = 1.0 / 500.0 + 1e-9  # the log is sampled at 500 Hz
        assert abs(step["onset_t"] - a) <= one_sample and abs(step["release_t"] - b) <= one_sample


def test_windows_and_the_errors_name_the_option(log_file, tmp_path, capsys):
    out = tmp_path / "w.npz"
    assert main(["split", str(log_file), "--out", str(out), "--windows", "1:3,4.5:6.5"]) == 0
    assert len(DemonstrationLibrary.load(out)) == 2
    assert "2 trials" in capsys.readouterr().out
    # exactly one way to cut
    assert main(["split", str(log_file), "--out", str(out)]) == 2
    assert "--contact, --windows, --marker" in capsys.readouterr().err
    both = ["--contact", "5", "--windows", "1:2"]
    assert main(["split", str(log_file), "--out", str(out), *both]) == 2
    capsys.readouterr()
    # contact options without --contact are refused, not ignored
    assert (
        main(["split", str(log_file), "--out", str(out), "--windows", "1:2", "--release", "3"]) == 2
    )
    assert "only with --contact" in capsys.readouterr().err
    # a malformed window and a params count that does not match are named
    assert main(["split", str(log_file), "--out", str(out), "--windows", "1-2"]) == 2
    assert "--windows" in capsys.readouterr().err
    argv = ["split", str(log_file), "--out", str(out), "--contact", "7.5", "--params", "d=1,2"]
    assert main(argv) == 2
    assert "--params" in capsys.readouterr().err
    # no contact strong enough: the detector's message, under --contact
    assert main(["split", str(log_file), "--out", str(out), "--contact", "500"]) == 2
    assert "--contact" in capsys.readouterr().err
    # not an asm file
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    assert main(["split", str(bad), "--out", str(out), "--contact", "5"]) == 2
    assert "LOG" in capsys.readouterr().err
