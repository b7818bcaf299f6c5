"""Tests of the pushing experiment (short configurations)."""

from __future__ import annotations

import numpy as np
import pytest

from sim.experiments import pushing as P
from sim.pushing_demonstrator import ExecutionResult, build_pushing_skill


@pytest.fixture(scope="module")
def skill():
    return build_pushing_skill("planar", duration=1.5, settle=0.2)


def _fake_result(final, contact_tail=True, path=None):
    path = np.array([[0.5, -0.2, 0.0], final]) if path is None else path
    n = 10
    contact = np.ones(n, bool)
    if not contact_tail:
        contact[n // 2 :] = False
    return ExecutionResult(
        recording=None,
        t=np.arange(n) * 0.001,
        wrench=np.zeros((n, 3)),
        f_des=None,
        box_path=path,
        ee_path=np.zeros((n, 3)),
        box_final=np.asarray(final, float),
        contact=contact,
    )


def test_metrics_known_answers(skill):
    tgt = skill.target
    # 3-4-5 triangle in cm, orientation off by 90° + 0.1 rad (a square box: 0.1 rad error)
    res = _fake_result([tgt[0] + 0.03, tgt[1] + 0.04, tgt[2] + np.pi / 2 + 0.1])
    m = P._metrics(res, skill)
    assert m["final_pos_error_m"] == pytest.approx(0.05)
    assert m["final_yaw_error_rad"] == pytest.approx(0.1)
    assert not m["slipped"]
    lost = P._metrics(_fake_result([tgt[0] + 0.1, tgt[1], tgt[2]], contact_tail=False), skill)
    assert lost["slipped"]
    # the demonstrated path itself has zero deviation
    same = _fake_result(skill.raw[0].box_final, path=skill.raw[0].box_path)
    assert P._metrics(same, skill)["path_deviation_m"] == pytest.approx(0.0, abs=1e-12)


def test_conditions_table_and_figures(tmp_path, skill):
    rows, results = P.run_conditions(skill, "planar", runs=1, K1=1.0)
    assert [r["condition"] for r in rows] == [c for c, *_ in P.CONDITIONS]
    for r in rows:
        assert np.isfinite(r["final_pos_error_m"]) and r["final_pos_error_m"] >= 0
    # without coupling the misplaced box starts 5 cm further along +x
    mis = results["Misplaced-No-Force"][0].box_path[0]
    d = results["Default-No-Force"][0].box_path[0]
    assert mis[0] - d[0] == pytest.approx(0.05, abs=0.01)
    # default conditions reach the target within 2 cm
    assert rows[0]["final_pos_error_m"] < 0.02
    summary = P.summarize(rows)
    P._write_table(summary, tmp_path / "t")
    assert (tmp_path / "t.csv").read_text().count("\n") == 5
    assert "Misplaced-With-Force" in (tmp_path / "t.md").read_text()
    P._figures(tmp_path, skill, results, None, "planar")
    assert (tmp_path / "fig3_force_deviation.png").stat().st_size > 0
    assert (tmp_path / "fig5_box_paths.png").stat().st_size > 0


def test_generalization_interpolation_beats_either_model(skill):
    rows, curves = P.run_generalization("planar", duration=1.5, n_demos=2)
    rmse = {r["model"]: r["rmse_force_N"] for r in rows}
    interp = rmse["interpolated GMR (A,B -> C)"]
    assert interp < rmse["model A alone"]
    assert interp < rmse["model B alone"]
    assert np.isfinite(rmse["LWR-RBF over wrist (A,B -> C)"])
    assert curves["A"].shape[1] == 3


def test_gain_sweep_one_call_writes_plot(tmp_path, skill):
    rows = P.sweep_gain([0.5, 2.0], "planar", skill=skill, runs=1, out=tmp_path)
    assert {r["K1"] for r in rows} == {0.5, 2.0}
    assert (tmp_path / "pushing_gain_sweep.png").stat().st_size > 0
    assert (tmp_path / "pushing_gain_sweep.csv").exists()


def test_bad_arguments():
    with pytest.raises(ValueError, match="env"):
        P.run_pushing_experiment("lego", out=None)
    with pytest.raises(ValueError, match="runs"):
        P.run_pushing_experiment("planar", runs=0, out=None)


def test_parallel_runs_equal_sequential_runs(skill):
    a, _ = P.run_conditions(skill, "planar", runs=1, K1=1.0)
    b, _ = P.run_conditions(skill, "planar", runs=1, K1=1.0, n_jobs=2)
    assert [r["final_pos_error_m"] for r in a] == [r["final_pos_error_m"] for r in b]
