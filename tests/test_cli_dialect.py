"""One dialect across the ``asm`` commands: comma lists, registry names, help, one table."""

import pytest

from sim import cli
from sim.cli.output import emit


@pytest.fixture
def calls(monkeypatch):
    """Replace the insertion experiment by a recorder of its keyword arguments."""
    from sim.insertion import experiment as insertion

    seen = []

    def fake(**kwargs):
        seen.append(kwargs)
        print("the experiment's own printout")  # must not reach the command's output
        return []

    monkeypatch.setattr(insertion, "run_insertion_experiment", fake)
    return seen


@pytest.mark.parametrize(
    "argv",
    [
        ["--robot", "lwr4,ur5", "--peg", "round,square"],
        ["--robot", "lwr4", "--robot", "ur5", "--peg", "round", "--peg", "square"],
    ],
)
def test_robot_and_peg_lists_are_comma_separated_like_methods(argv, calls, tmp_path, capsys):
    assert cli.main(["insertion", *argv, "--out", str(tmp_path)]) == 0
    assert calls[-1]["robots_pegs"] == (("lwr4", "round"), ("ur5", "square"))
    assert "own printout" not in capsys.readouterr().out


def test_a_bad_robot_in_a_list_is_named(capsys, tmp_path):
    assert cli.main(["insertion", "--robot", "lwr4,kuka", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "--robot: invalid choice: 'kuka' (choose from lwr4, ur5" in err


def test_methods_take_the_registry_names(calls, tmp_path):
    assert cli.main(["insertion", "--methods", "lwr,interp-gmr", "--out", str(tmp_path)]) == 0
    assert calls[-1]["methods"] == ("lwr", "gmr")  # the experiment's own name for it
    assert cli._registry_method({"method": "gmr"})["method"] == "interp-gmr"


def test_cv_models_are_a_comma_list_too(capsys):
    assert cli.main(["cv", "--cv", "paper", "--model", "lwr,nearest", "--model", "lwr"]) == 0
    lines = capsys.readouterr().out.splitlines()
    models = [line.split()[0] for line in lines[2:] if line.strip() and not line.startswith("(")]
    assert models == ["lwr"] * 7 + ["nearest"] * 7  # 6 test depths + the mean; lwr once


def test_the_dmp_demo_is_a_subcommand():
    parser = cli.build_parser()
    args = parser.parse_args(["dmp-demo", "--out", "x"])
    assert args.func is cli._cmd_dmp_demo


def test_help_explains_cv_paper_in_words(capsys):
    assert cli.main(["cv", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "fit on the library depths 16, 14, ..., 4 cm" in text
    assert "score the evaluation depths 15, 13, ..., 5 cm" in text
    assert "run-YYYYmmdd-HHMMSS" not in text  # cv writes no files
    assert cli.main(["demo", "--help"]) == 0
    assert "run-YYYYmmdd-HHMMSS" in " ".join(capsys.readouterr().out.split())


def test_a_table_leaves_out_the_columns_blank_in_every_row(capsys):
    class Args:
        quiet = json = False

    rows = [
        {"method": "lwr", "rmse_N": 0.5, "stops": 0, "stop_reason": "", "success": True},
        {"method": "nearest", "rmse_N": 0.7, "stops": 0, "stop_reason": None, "success": True},
    ]
    emit(rows, Args(), "title")
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "title"
    assert lines[1].split() == ["method", "rmse_N", "success"]
    assert lines[2].split() == ["lwr", "0.5", "yes"]
    assert lines[4] == "(zero, false or empty in every row: stops, stop_reason)"


def test_the_demo_shows_progress_bars(monkeypatch, tmp_path, capsys):
    from sim.demos import pipeline

    monkeypatch.setattr(
        "sim.insertion.demonstrator.demonstrate",
        lambda *a, **k: (_ for _ in ()).throw(RuntimeError("stop after the bar started")),
    )
    with pytest.raises(RuntimeError):
        pipeline.run(tmp_path, depths=(0.16, 0.12))
    assert "demonstrations:" in capsys.readouterr().err  # the tqdm bar
