"""K5 against a displaced hole (sim.insertion.ilc_displaced): the library at the nominal hole,
the iterative learning's repetitions against a hole moved sideways.

Known answers: the rows' layout and offsets; a hole moved 2 mm off the demonstrated axis makes
the first repetition track worse than the nominal hole does (the peg meets the entry's side
first: the sideways force the displaced-hole test of the environment measures), and with no
displacement the repetitions have nothing to learn (the ratio stays near 1).
"""

from __future__ import annotations

import pytest

from sim.insertion.ilc_displaced import displaced_ilc, sweep_hole_offset

KW = {"library_depths": (0.16, 0.12, 0.08), "repetitions": 2, "physics": "bore"}


@pytest.fixture(scope="module")
def sweep():
    return sweep_hole_offset("lwr4", "round", offsets=(0.0, 0.002), seeds=(0,), **KW)


@pytest.mark.slow
def test_rows_per_offset_and_seed(sweep):
    assert [(r["offset_mm"], r["seed"]) for r in sweep] == [(0.0, 0), (2.0, 0)]
    for r in sweep:
        assert r["rmse_last_over_first"] == pytest.approx(r["rmse_last_N"] / r["rmse_first_N"])
        assert 0.5 < r["duration_last_over_first"] < 1.5


def test_a_displaced_hole_is_felt_and_the_nominal_one_leaves_nothing_to_learn(sweep):
    nominal, moved = sweep
    assert moved["rmse_first_N"] > nominal["rmse_first_N"]
    assert nominal["rmse_last_over_first"] == pytest.approx(1.0, abs=0.15)


def test_one_run_gives_one_row_per_repetition():
    rows = displaced_ilc("lwr4", "round", 0.001, **KW)
    assert [r["repetition"] for r in rows] == [1, 2]
    assert all(r["offset_mm"] == 1.0 and r["force_rmse_N"] > 0 for r in rows)
