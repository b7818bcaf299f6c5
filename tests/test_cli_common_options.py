"""The options every ``asm`` command shares: which command has which, and that they work.

``--out``, ``--json`` and ``--quiet`` are on every command; ``--jobs`` (with
``--dask-scheduler``) on every command that runs simulations in parallel; ``--seed`` on every
command that draws random numbers. ``dmp-demo`` is deterministic and runs in one process, so
it has neither ``--seed`` nor ``--jobs`` (and says so in one line when given one).
``asm robot check`` reads a file and prints: ``--json`` and ``--quiet`` only, on the verb.
"""

from __future__ import annotations

import argparse
import json

import jsonschema
import pytest

from sim import cli
from sim.cli.json_schema import SCHEMAS

#: command -> the shared options it has
SHARED = {
    "demo": {"--out", "--json", "--quiet", "--jobs", "--seed", "--dask-scheduler"},
    "insertion": {"--out", "--json", "--quiet", "--jobs", "--seed", "--dask-scheduler"},
    "pushing": {"--out", "--json", "--quiet", "--jobs", "--seed", "--dask-scheduler"},
    "reproduce": {"--out", "--json", "--quiet", "--jobs", "--dask-scheduler"},
    "sensitivity": {"--out", "--json", "--quiet", "--jobs", "--dask-scheduler"},
    "cv": {"--json", "--quiet", "--jobs", "--seed", "--dask-scheduler"},
    "dmp-demo": {"--out", "--json", "--quiet"},
    "import-bag": {"--out", "--json", "--quiet"},
    "import": {"--out", "--json", "--quiet"},
    "split": {"--out", "--json", "--quiet"},
    # a group of verbs: ``asm robot check`` writes no file and runs nothing in parallel; its
    # --json and --quiet are the verb's (tests/test_robot_description.py)
    "robot": set(),
}
ALL = {"--out", "--json", "--quiet", "--jobs", "--seed", "--dask-scheduler"}


def _sub() -> dict[str, argparse.ArgumentParser]:
    parser = cli.build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


@pytest.mark.parametrize("name", sorted(SHARED))
def test_each_command_has_exactly_its_shared_options(name):
    flags = {f for a in _sub()[name]._actions for f in a.option_strings}
    assert flags & ALL == SHARED[name]


def test_every_command_is_listed():
    assert set(_sub()) == set(SHARED)


def test_dmp_demo_refuses_jobs_without_a_hint_about_lists(capsys):
    assert cli.main(["dmp-demo", "--jobs", "2"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "asm dmp-demo: error: unrecognized arguments: --jobs 2"


def test_a_list_typed_with_spaces_still_gets_the_hint(capsys):
    assert cli.main(["pushing", "--K2", "1", "0", "0"]) == 2
    assert "lists are comma-separated" in capsys.readouterr().err


@pytest.mark.slow
def test_cv_takes_jobs_and_runs_the_same(capsys):
    base = ["cv", "--model", "lwr,nearest", "--json"]
    assert cli.main(base) == 0
    one = json.loads(capsys.readouterr().out)
    assert cli.main([*base, "--jobs", "2"]) == 0
    two = json.loads(capsys.readouterr().out)
    assert one["tables"] == two["tables"]  # offline scores do not depend on --jobs


def _bag(tmp_path):
    pytest.importorskip("rosbags")
    from test_rosbag import wrench_series, write_bag

    return write_bag(tmp_path / "b0", "sqlite3", {"/wrench": wrench_series()})


@pytest.mark.parametrize("flag", ["--out", "-o", "--output"])
def test_import_bag_takes_out_like_every_command(tmp_path, capsys, flag):
    bag, out = _bag(tmp_path), tmp_path / "lib.npz"
    argv = ["import-bag", str(bag), flag, str(out), "--wrench-topic", "/wrench"]
    assert cli.main([*argv, "--param", "depth=0.1"]) == 0
    assert out.exists() and "1 recording from 1 bag)" in capsys.readouterr().out


def test_import_bag_json_is_one_valid_document(tmp_path, capsys):
    bag, out = _bag(tmp_path), tmp_path / "lib.npz"
    argv = ["import-bag", str(bag), "--out", str(out), "--wrench-topic", "/wrench"]
    assert cli.main([*argv, "--param", "depth=0.1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)  # the whole of stdout
    jsonschema.validate(doc, SCHEMAS["import-bag"])
    assert doc["files"] == ["lib.npz"] and doc["out"] == str(tmp_path)
    (row,) = doc["tables"]["rows"]
    assert row["recording"] == 0 and row["depth"] == 0.1
    assert row["n_samples"] == 201 and row["duration_s"] == pytest.approx(2.0)


def test_import_json_is_one_valid_document(tmp_path, capsys):
    src, out = tmp_path / "board.csv", tmp_path / "board.npz"
    src.write_text("f\n1\n2\n4\n")
    argv = ["import", str(src), "--format", "csv", "--out", str(out), "--rate", "20"]
    assert cli.main([*argv, "--column", "f=Fz", "--param", "depth=0.13", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    jsonschema.validate(doc, SCHEMAS["import"])
    (row,) = doc["tables"]["rows"]
    assert row == {"recording": 0, "n_samples": 3, "duration_s": 0.1, "depth": 0.13}
