"""Replayed vs guided side by side: the pairing of figures and the RMSE table (known answers)."""

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg
import numpy as np
import pytest

from sim.insertion.recording_comparison import rmse_table, side_by_side


def _png(path, h, w, value):
    mpimg.imsave(path, np.full((h, w, 3), value, dtype=np.float32))


def test_side_by_side_pairs_same_named_figures(tmp_path):
    a, b = tmp_path / "replayed", tmp_path / "guided"
    a.mkdir()
    b.mkdir()
    _png(a / "fig5_forces_lwr4_round.png", 200, 300, 0.2)
    _png(b / "fig5_forces_lwr4_round.png", 200, 300, 0.8)
    _png(a / "fig8_phase_ur5_round.png", 100, 100, 0.2)  # no partner: left out
    _png(a / "insertion_overview.png", 100, 100, 0.2)  # not one of Figs. 5-8
    _png(b / "insertion_overview.png", 100, 100, 0.2)
    (path,) = side_by_side(a, b, tmp_path / "out")
    assert path.name == "fig5_forces_lwr4_round_replayed_vs_guided.png"
    img = mpimg.imread(path)
    assert img.shape[1] == 600  # the two 300-px columns side by side at 100 dpi
    # the left half shows the darker (replayed) image, the right half the lighter one
    mid = img.shape[0] // 2
    assert img[mid, 150, 0] < 0.4 < 0.6 < img[mid, 450, 0]
    with pytest.raises(ValueError, match="left"):
        side_by_side(tmp_path / "nope", b, tmp_path / "out")


def test_rmse_table_means_and_ratio():
    rows = [
        {"robot": "lwr4", "peg": "round", "method": "lwr", "force_rmse_N": 1.0},
        {"robot": "lwr4", "peg": "round", "method": "lwr", "force_rmse_N": 2.0},
        {"robot": "lwr4", "peg": "round", "method": "nearest", "force_rmse_N": 3.0},
        {"robot": "lwr4", "peg": "round", "method": "nearest", "force_rmse_N": math.nan},
    ]
    (r,) = rmse_table({"guided": rows})
    assert r["recording"] == "guided"
    assert r["rmse_lwr_N"] == pytest.approx(1.5)
    assert r["rmse_nearest_N"] == pytest.approx(3.0)  # the NaN execution left out
    assert r["lwr_over_nearest"] == pytest.approx(0.5)
