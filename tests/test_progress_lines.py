"""Progress of the parallel runs (``sim.insertion.runs.run_parallel``) from the first run on."""

from __future__ import annotations

import io

from sim.insertion import runs


def _square(x):
    return x * x


class _NotATerminal(io.StringIO):
    def isatty(self) -> bool:
        return False


def test_a_line_per_finished_run_when_stderr_is_not_a_terminal(monkeypatch):
    err = _NotATerminal()
    monkeypatch.setattr("sys.stderr", err)
    assert runs.run_parallel(_square, [(1,), (2,), (3,)], 1, False, "runs") == [1, 4, 9]
    lines = err.getvalue().splitlines()
    assert lines[0] == "runs: 0/3 started"
    assert [line.split(",")[0] for line in lines[1:]] == [
        "runs: 1/3 done",
        "runs: 2/3 done",
        "runs: 3/3 done",
    ]
    assert all(line.endswith(" s") for line in lines[1:])


def test_quiet_prints_nothing_and_keeps_the_order(monkeypatch):
    err = _NotATerminal()
    monkeypatch.setattr("sys.stderr", err)
    assert runs.run_parallel(_square, [(3,), (1,), (2,)], 2, True, "runs") == [9, 1, 4]
    assert err.getvalue() == ""
