"""The ``asm demo`` pipeline's result rows against hand-made executions with known errors."""

import numpy as np
import pytest
from _insertion_standin import linear_execution

from sim.demos.pipeline import _result_rows
from sim.insertion.execution import ExecutionResult


def _result(expected_fz: float, measured_fz: float) -> ExecutionResult:
    n = 11
    exp = np.zeros((n, 6))
    exp[:, 2] = expected_fz
    mes = np.zeros((n, 6))
    mes[:, 2] = measured_fz
    mes[:, 0] = 3.0  # 3 N sideways, never expected
    pose = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    return linear_execution(
        exp, mes, final_depth=0.12, pose=pose, tau=0.8, target_depth=0.13, depth_reached=0.12
    )


class _Constant:
    """A fitted model stand-in whose profile is a constant Fz (N)."""

    def __init__(self, fz):
        self.fz = fz

    def profile(self, params):
        def p(s):
            out = np.zeros((np.size(s), 6))
            out[:, 2] = self.fz
            return out

        return p


def test_result_rows_measure_each_method_against_its_own_and_the_lwr_reference():
    results = {"lwr": _result(-10.0, -6.0), "nearest": _result(-14.0, -6.0)}
    fitted = {"lwr": _Constant(-10.0), "nearest": _Constant(-14.0)}
    lwr, nn = _result_rows(fitted, results, 0.13)
    assert [lwr["method"], nn["method"]] == ["lwr", "nearest"]
    assert lwr["depth_cm"] == 13.0
    assert lwr["force_rmse_N"] == pytest.approx(5.0)  # sqrt(3^2 + 4^2)
    assert lwr["force_rmse_vs_lwr_N"] == pytest.approx(5.0)
    assert nn["force_rmse_N"] == pytest.approx(np.hypot(3.0, 8.0))
    assert nn["force_rmse_vs_lwr_N"] == pytest.approx(5.0)  # measured against the LWR forces
    assert lwr["peak_force_N"] == pytest.approx(np.hypot(3.0, 6.0))
    assert lwr["relative_duration"] == pytest.approx(1.25)
    assert lwr["depth_reached_cm"] == pytest.approx(12.0)
    assert lwr["success"] is True and lwr["protective_stop"] is False
