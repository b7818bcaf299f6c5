"""The ``asm`` options are checked before anything runs, each error naming its flag.

``sim.cli.main`` runs in-process with the experiments replaced by recorders, so a test sees
both the message on stderr and whether an execution was started.
"""

from __future__ import annotations

import pytest

from sim import cli
from sim.cli.options import float_list, gain_list, model_name


@pytest.fixture
def calls(monkeypatch):
    """Replace the experiments by recorders of their keyword arguments."""
    from sim.insertion import experiment as insertion
    from sim.pushing import experiment as pushing

    seen: list[tuple[str, dict]] = []

    def fake_pushing(**kwargs):
        seen.append(("pushing", kwargs))
        return {"summary": [{"condition": "x"}]}

    def fake_insertion(**kwargs):
        seen.append(("insertion", kwargs))
        return []

    monkeypatch.setattr(pushing, "run_pushing_experiment", fake_pushing)
    monkeypatch.setattr(insertion, "run_insertion_experiment", fake_insertion)
    return seen


BAD = [
    (["pushing", "--K1", "-5"], "--K1: expected a non-negative gain, got -5"),
    (["pushing", "--K1", "nan"], "--K1: expected a non-negative gain, got nan"),
    (["pushing", "--K1", "inf"], "--K1: expected a non-negative gain, got inf"),
    (["pushing", "--K1", "ten"], "--K1: expected a non-negative gain, got ten"),
    (["pushing", "--K2", "-1,0,0"], "--K2: expected comma-separated numbers"),
    (["pushing", "--K2", "1,nan,0"], "--K2: expected comma-separated numbers"),
    (["pushing", "--K2", "1,0"], "--K2: expected one gain or three"),
    (["pushing", "--K2", "1", "0", "0"], "lists are comma-separated"),
    (["pushing", "--sweep-K1", "1,-2"], "--sweep-K1: expected comma-separated numbers"),
    (["pushing", "--runs", "0"], "--runs: expected a positive integer, got 0"),
    (["pushing", "--runs", "-2"], "--runs: expected a positive integer, got -2"),
    (["pushing", "--seed", "-1"], "--seed: expected a non-negative integer, got -1"),
    (["pushing", "--jobs", "0"], "--jobs: expected a positive integer (or -1), got 0"),
    (["pushing", "--gain-offset", "-0.05"], "--gain-offset: expected a positive distance"),
    (["pushing", "--K1", "3", "--gain-offset", "0.05"], "--gain-offset: only used when K1"),
    (["pushing", "--wrench-source", "wrist_sensor"], "--wrench-source: only for --env baxter"),
    (["pushing", "--model", "gauss"], "--model: unknown model 'gauss'; choose from lwr"),
    (["insertion", "--model", "gauss"], "--model: unknown model 'gauss'"),
    (["insertion", "--library-depths", "0.16,-0.14"], "--library-depths: hole depths must lie"),
    (["insertion", "--eval-depths", "0.5"], "--eval-depths: hole depths must lie"),
    (["insertion", "--eval-depths", "0.02"], "--eval-depths: [0.02] m outside the library"),
    (["insertion", "--methods", "nearest"], "--methods: 'lwr' (the generalized reference)"),
    (["insertion", "--methods", "lwr,magic"], "--methods: unknown ['magic']"),
    (["insertion", "--peg", "square"], "--peg: give --robot as well"),
    (
        [
            "insertion",
            "--robot",
            "lwr4",
            "--robot",
            "ur5",
            "--peg",
            "round",
            "--peg",
            "square",
            "--peg",
            "round",
        ],
        "--peg: expected one peg or one per --robot (2), got 3",
    ),
    (["insertion", "--ilc-repetitions", "-1"], "--ilc-repetitions: expected a non-negative"),
    (["insertion", "--scheme", "cartesian_admittance,magic"], "--scheme: invalid choice: 'magic'"),
    (["cv", "--noise", "-0.1"], "--noise: expected a non-negative standard deviation"),
    (["cv", "--model", "lwr", "--set", "bandwith=0.03"], "--set: no selected model has"),
]


@pytest.mark.parametrize(("argv", "needle"), BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_option_is_refused_before_any_execution(argv, needle, calls, capsys, tmp_path):
    code = cli.main([*argv, *(["--out", str(tmp_path)] if argv[0] != "cv" else [])])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert needle in lines[0]
    assert lines[0].startswith(f"asm {argv[0]}: error: ")
    assert calls == []  # nothing was executed


def test_good_options_reach_the_experiments(calls, capsys, tmp_path):
    argv = ["pushing", "--K1", "0", "--K2", "1,0,0.5", "--sweep-K1", "0,2.5e-1,10"]
    assert cli.main([*argv, "--out", str(tmp_path), "--model", "gmr"]) == 0
    ((name, kw),) = calls
    assert name == "pushing"
    assert kw["K1"] == 0.0 and kw["K2"] == [1.0, 0.0, 0.5] and kw["K1_sweep"] == [0, 0.25, 10]
    assert type(kw["sensory_model"]).__name__ == "InterpolatedGMRRegressor"  # alias resolved
    assert kw["generalization"] and "gain_offset" not in kw and "env_kwargs" not in kw
    assert (
        cli.main(
            [
                "pushing",
                "--out",
                str(tmp_path),
                "--env",
                "baxter",
                "--gain-offset",
                "0.03",
                "--wrench-source",
                "wrist_sensor",
                "--no-generalization",
            ]
        )
        == 0
    )
    kw = calls[-1][1]
    assert kw["gain_offset"] == 0.03 and kw["env_kwargs"] == {"wrench_source": "wrist_sensor"}
    assert kw["sensory_model"] is None and not kw["generalization"]
    assert (
        cli.main(
            [
                "insertion",
                "--out",
                str(tmp_path),
                "--robot",
                "ur5",
                "--methods",
                "lwr,nearest_lower",
                "--ilc-repetitions",
                "0",
                "--model",
                "Interp_GMR",
            ]
        )
        == 0
    )
    kw = calls[-1][1]
    assert kw["robots_pegs"] == (("ur5", "round"),)
    assert kw["methods"] == ("lwr", "nearest_lower") and kw["ilc_repetitions"] == 0
    assert kw["sensory_model"].get_params()["out_of_range"] == "clamp"


def test_a_failing_run_reports_on_its_own_line_and_names_partial_results(
    monkeypatch, capsys, tmp_path
):
    import weakref

    from tqdm import tqdm

    from sim.pushing import experiment as pushing

    bars = []

    def failing(**kwargs):
        bar = tqdm(total=3, desc="Table I", mininterval=0)
        bar.update(1)  # a bar is on screen, mid-line, held by this function
        bars.append(weakref.ref(bar))
        (kwargs["out"] / "pushing_runs.csv").write_text("condition\n")
        raise ValueError("K2: expected size 3")

    monkeypatch.setattr(pushing, "run_pushing_experiment", failing)
    (tmp_path / "old_table.csv").write_text("from an earlier run\n")
    assert cli.main(["pushing", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert "asm pushing: error: K2: expected size 3" in lines  # a line of its own
    assert bars[0]() is None  # released (and so closed) by the report, not later below it
    assert err.rindex("Table I") < err.index("asm pushing: error")
    (note,) = [line for line in lines if "note:" in line]
    assert "pushing_runs.csv" in note and "incomplete" in note
    assert "old_table.csv" not in note  # untouched by the failed run


@pytest.mark.parametrize(
    ("text", "values"),
    [("1,0,0", [1, 0, 0]), ("-1,0.5", [-1, 0.5]), ("-2e-3", [-0.002]), (" 1, 2 ,", [1, 2])],
)
def test_lists_are_comma_separated_and_may_be_negative(text, values):
    assert float_list(text) == values


def test_negative_lists_parse_as_values_not_flags():
    parser = cli.build_parser()
    args = parser.parse_args(["insertion", "--library-depths", "-0.1,0.2"])
    assert args.library_depths == [-0.1, 0.2]  # refused later, by name, as a depth
    with pytest.raises(Exception, match="non-negative"):
        gain_list("-1")


@pytest.mark.parametrize(
    ("argv", "key", "value"),
    [
        (["insertion", "--library-depths", "-2e-3,1"], "library_depths", [-0.002, 1.0]),
        (["insertion", "--library-depths", "-.5"], "library_depths", [-0.5]),
        (["insertion", "--library-depths=-1,2"], "library_depths", [-1.0, 2.0]),
        # an option of a mutually exclusive group, and a short flag
        (
            ["import-bag", "b", "--wrench-topic", "w", "-o", "x", "--pose-topic", "-1"],
            "pose_topic",
            "-1",
        ),
        (["import-bag", "b", "--wrench-topic", "w", "-o", "-1,2"], "output", "-1,2"),
    ],
)
def test_a_value_that_starts_with_a_minus_sign_is_the_options_value(argv, key, value):
    args, extra = cli.build_parser().parse_known_args(argv)
    assert getattr(args, key) == value and extra == []


def test_a_negative_list_after_a_flag_without_value_is_a_stray_argument(capsys):
    parser = cli.build_parser()
    args, extra = parser.parse_known_args(["pushing", "--quick", "-1,0"])
    assert args.quick and extra == ["-1,0"]
    assert cli.main(["pushing", "--quick", "-1,0"]) == 2
    err = capsys.readouterr().err
    assert "unrecognized arguments: -1,0" in err
    _, extra = parser.parse_known_args(["pushing", "--", "--K2", "-1,0"])
    assert extra[-2:] == ["--K2", "-1,0"]  # after "--" nothing is joined


def test_the_parser_and_the_failure_report_use_no_private_name_of_argparse_or_tqdm():
    from pathlib import Path

    import sim

    root = Path(sim.__file__).parent
    for name in ("cli/options.py", "cli/output.py"):
        text = (root / name).read_text()
        assert "_negative_number_matcher" not in text and "_instances" not in text, name


@pytest.mark.parametrize(("alias", "canonical"), [("gmr", "interp-gmr"), ("HMM", "hmm-gmr")])
def test_model_option_resolves_registry_aliases(alias, canonical):
    assert model_name(alias) == canonical
