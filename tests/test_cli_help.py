"""Every ``asm`` option is spelled in full and shows its default in ``--help`` (issue 23)."""

from __future__ import annotations

import argparse

import pytest

from sim import cli


def _sub_parsers() -> dict[str, argparse.ArgumentParser]:
    parser = cli.build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


SUB = _sub_parsers()


def _options(parser: argparse.ArgumentParser):
    for action in parser._actions:
        if action.option_strings and action.nargs != 0 and not action.required:
            yield action


def test_every_command_is_walked():
    assert {"demo", "dmp-demo", "insertion", "pushing", "cv", "import-bag", "import"} <= set(SUB)
    assert {"reproduce", "sensitivity"} <= set(SUB)


@pytest.mark.parametrize("name", sorted(SUB))
def test_every_optional_argument_names_its_default(name):
    parser = SUB[name]
    missing = []
    for action in _options(parser):
        text = parser._get_formatter()._expand_help(action) if action.help else ""
        if "default" not in text.lower():
            missing.append(action.option_strings[-1])
    assert not missing, f"asm {name}: options whose help shows no default: {missing}"


def test_a_default_is_shown_as_it_is_typed(capsys):
    assert cli.main(["insertion", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "(default cartesian_admittance)" in out  # --scheme: a list, typed comma-separated
    assert "(default asm_output)" in out  # --out
    assert "(default 0)" in out  # --seed
    assert "(default )" not in out


def test_an_empty_list_default_reads_none(capsys):
    assert cli.main(["cv", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "bandwidth=0.03 (m) or n_states=8 (default none)" in out  # --set, repeatable


@pytest.mark.parametrize(
    ("argv", "flag"),
    [
        (["reproduce", "--seed", "3"], "--seed"),  # not --seeds
        (["reproduce", "--seed=3"], "--seed=3"),
        (["insertion", "--rob", "lwr4"], "--rob"),  # not --robot
        (["pushing", "--sweep", "1,2"], "--sweep"),  # not --sweep-K1
        (["cv", "--per"], "--per"),  # not --per-channel
        (["sensitivity", "--exp", "insertion"], "--exp"),  # not --experiment
    ],
)
def test_an_abbreviated_option_is_refused(argv, flag, capsys, monkeypatch):
    import sim.reproduce

    def never(**kwargs):  # pragma: no cover - reached only if the abbreviation were taken
        raise AssertionError("ran")

    monkeypatch.setattr(sim.reproduce, "run_reproduce", never)
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert flag in err and "unrecognized arguments" in err


def test_every_parser_refuses_abbreviations():
    assert cli.build_parser().allow_abbrev is False
    assert all(p.allow_abbrev is False for p in SUB.values())


def test_an_abbreviation_names_the_option_it_may_mean(capsys):
    assert cli.main(["reproduce", "--seed", "3"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == ("asm reproduce: error: unrecognized arguments: --seed 3 (did you mean --seeds?)")
