"""One ratio direction, LWR / nearest, named in the column (issue 23, section 2)."""

from __future__ import annotations

import pytest

from sim.insertion.summary import method_summary, summarize


def _row(method: str, depth: float, rmse: float) -> dict:
    return {
        "robot": "lwr4",
        "peg": "round",
        "scheme": "cartesian_admittance",
        "method": method,
        "depth_cm": depth,
        "force_rmse_N": rmse,
        "force_rmse_vs_lwr_N": rmse,
        "torque_rmse_Nm": 0.0,
        "reference_gap_N": 0.0,
        "peak_force_N": 10.0,
        "relative_duration": 1.0,
        "duration_s": 1.0,
        "ideal_duration_s": 1.0,
        "depth_reached_cm": depth,
        "success": True,
        "protective_stop": False,
        "stop_reason": "",
    }


ROWS = [
    _row("lwr", 13, 1.0),
    _row("lwr", 9, 2.0),
    _row("nearest", 13, 4.0),
    _row("nearest", 9, 2.0),
]


def test_stdout_and_summary_file_give_the_same_ratio_lwr_over_nearest():
    # LWR 1.5 N, nearest 3.0 N: LWR / nearest = 0.5 in both tables
    by_method = {r["method"]: r for r in method_summary(ROWS)}
    assert by_method["nearest"]["rmse_ratio_lwr_over_method"] == pytest.approx(0.5)
    assert by_method["lwr"]["rmse_ratio_lwr_over_method"] == pytest.approx(1.0)
    (wide,) = summarize(ROWS)
    assert wide["rmse_ratio_lwr_over_nearest"] == pytest.approx(0.5)


def test_no_table_carries_the_other_direction():
    keys = {k for r in method_summary(ROWS) for k in r} | set(summarize(ROWS)[0])
    assert not any("to_lwr" in k or "over_lwr" in k for k in keys)
