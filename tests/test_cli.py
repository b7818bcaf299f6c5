"""The ``asm`` command line: options, one-line errors, JSON output, end-to-end smoke runs."""

import json
import subprocess
import sys

import numpy as np
import pytest

from sim.cli import main


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "sim.cli", *args], capture_output=True, text=True, timeout=120
    )


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["insertion", "--robot", "kuka"], "invalid choice: 'kuka'"),
        (["insertion", "--eval-depths", "0.2"], "outside the library's range"),
        (["insertion", "--eval-depths", "abc"], "expected comma-separated numbers"),
        (["insertion", "--methods", "magic"], "--methods: unknown ['magic']"),
        (["pushing", "--runs", "0"], "expected a positive integer"),
        (["pushing", "--quick", "--K2", "1,0"], "--K2: expected one gain or three"),
        (["insertion", "--scheme", "magic"], "invalid choice: 'magic' (choose from cartesian"),
        (["cv", "no/such/library.npz"], "library: no such file or folder"),
        (["frobnicate"], "invalid choice: 'frobnicate'"),
    ],
)
def test_bad_input_gives_one_line_error_and_exit_2(args, needle):
    proc = _run(*args)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert needle in lines[0]
    assert "Traceback" not in proc.stderr


def test_malformed_library_file(tmp_path, capsys):
    bad = tmp_path / "lib.npz"
    bad.write_bytes(b"definitely not an npz archive")
    assert main(["cv", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "library: " in err and "is damaged or not an asm file" in err
    assert err.count(repr(str(bad))) == 1  # the file is named once, prefixes not stacked


def test_unwritable_output_folder(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["demo", "--out", str(blocker / "sub")]) == 2
    assert "--out: cannot write to" in capsys.readouterr().err


def test_cv_on_a_saved_library_with_hyper_parameters(tmp_path, capsys):
    from asm.data import DemonstrationLibrary
    from asm.synthetic import make_insertion_like_library

    X, y, _ = make_insertion_like_library(n_samples=120, noise=0.1, random_state=0)
    path = tmp_path / "lib.npz"
    DemonstrationLibrary.from_table(X, y, ["depth"]).save(path)
    assert main(["cv", str(path), "--json", "--model", "lwr", "--set", "bandwidth=0.05"]) == 0
    rows = json.loads(capsys.readouterr().out)["tables"]["rows"]
    assert np.isfinite([r["rmse_N"] for r in rows]).all()
    assert main(["cv", str(path), "--set", "no_such_param=1"]) == 2


@pytest.mark.slow
def test_insertion_compares_two_schemes_side_by_side(tmp_path, capsys):
    args = ["insertion", "--quick", "--json", "--out", str(tmp_path)]
    assert main([*args, "--scheme", "cartesian_admittance,joint_coupling"]) == 0
    rows = json.loads(capsys.readouterr().out)["tables"]["rows"]
    by_scheme = {}
    for r in rows:
        by_scheme.setdefault(r["scheme"], set()).add((r["method"], r["depth_cm"]))
    assert set(by_scheme) == {"cartesian_admittance", "joint_coupling"}
    assert by_scheme["cartesian_admittance"] == by_scheme["joint_coupling"]  # same executions
    summary = (tmp_path / "insertion_summary.csv").read_text()
    assert "cartesian_admittance" in summary and "joint_coupling" in summary


def test_demo_pipeline_small(tmp_path):
    from sim.demos import pipeline

    rows = pipeline.run(tmp_path, quiet=True, library_depths=(0.16, 0.12, 0.08), n_states=4)
    by = {r["method"]: r for r in rows}
    assert set(by) == {"lwr", "nearest"}
    assert by["lwr"]["success"]
    for name in ("demo_cv.csv", "demo_results.csv", "demo_execution.png", "library.npz"):
        assert (tmp_path / name).is_file()
