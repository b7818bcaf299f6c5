"""Figures read at a glance: both measured runs, one colour per method, labelled lines, torques.

The figures are drawn from hand-made executions and inspected as matplotlib objects (the
lines' labels and colours, the texts), not as pixels.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

from sim.demos import pipeline
from sim.insertion import figures
from tests.test_pipeline import _Constant, _result


@pytest.fixture
def drawn(monkeypatch):
    """Collect the figures instead of closing them."""
    figs = []
    close = plt.close
    monkeypatch.setattr(plt, "close", lambda fig=None: figs.append(fig))
    yield figs
    for fig in figs:
        close(fig)


@pytest.fixture
def runs():
    """Two hand-made executions at 13 cm (LWR-4, round peg): the LWR and the nearest method."""
    out = []
    for m, fz in (("lwr", -10.0), ("nearest", -14.0)):
        r = _result(fz, -6.0)
        r.info = {"robot": "lwr4", "peg": "round", "method": m, "depth": 0.13}
        out.append(r)
    return out


def _labels(fig):
    return [line.get_label() for ax in fig.axes for line in ax.get_lines()]


def _colour_of(fig, label):
    (line,) = [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_label() == label]
    return matplotlib.colors.to_hex(line.get_color())


def test_demo_figures(drawn, tmp_path):
    from asm.data import DemonstrationLibrary
    from asm.synthetic import make_insertion_like_library

    X, y, _ = make_insertion_like_library((0.16, 0.12, 0.08), n_samples=50, random_state=0)
    library = DemonstrationLibrary.from_table(X, y, ["depth"])
    results = {"lwr": _result(-10.0, -6.0), "nearest": _result(-14.0, -6.0)}
    for r in results.values():
        r.tau = 1.0  # progress = t / tau: no phase stopping, the curves overlap the ideal
    fitted = {"lwr": _Constant(-10.0), "nearest": _Constant(-14.0)}
    pipeline._figures(tmp_path, library, fitted, results, 0.13)
    lib_fig, exe_fig = drawn
    assert {"16 cm", "12 cm", "8 cm", "generalized (LWR), 13 cm"} <= set(_labels(lib_fig))
    ylabels = [ax.get_ylabel() for ax in lib_fig.axes]
    assert ylabels == ["Fx (N)", "Fy (N)", "Fz (N)", "Mx (N·m)", "My (N·m)", "Mz (N·m)"]
    labels = set(_labels(exe_fig))
    assert {
        "measured, tracking generalized (LWR)",
        "measured, tracking nearest demonstration",
        "reference: generalized (LWR)",
        "reference: nearest demonstration",
    } <= labels  # both measured runs, not one
    lwr_blue = matplotlib.colors.to_hex(figures.COLORS["lwr"])
    assert _colour_of(lib_fig, "generalized (LWR), 13 cm") == lwr_blue
    assert _colour_of(exe_fig, "reference: generalized (LWR)") == lwr_blue
    assert _colour_of(exe_fig, "measured, tracking generalized (LWR)") == lwr_blue
    texts = [t.get_text() for ax in exe_fig.axes for t in ax.texts]
    assert any(t.startswith("the curves overlap") for t in texts)  # identical progress curves
    assert "ideal (no phase stopping)" in labels


def test_every_dashed_line_of_the_overview_has_a_label(drawn, runs, tmp_path):
    figures._overview(tmp_path, runs)
    (fig,) = drawn
    for ax in fig.axes:
        for line in ax.get_lines():
            if line.get_linestyle() in ("--", ":"):
                assert not line.get_label().startswith("_"), line.get_label()
    points = {
        matplotlib.colors.to_hex(line.get_color())
        for line in fig.axes[0].get_lines()
        if line.get_marker() == "o"
    }
    assert points == {matplotlib.colors.to_hex(figures.COLORS[m]) for m in ("lwr", "nearest")}


def test_execution_panels_show_torques_too(drawn, runs, tmp_path):
    figures._execution_panels(tmp_path, "lwr4", "round", 0.13, runs)
    wrench, phase = drawn
    assert len(phase.axes[0].texts) == 0  # progress 0.2 behind the ideal (tau 0.8): no overlap note
    assert [ax.get_ylabel() for ax in wrench.axes] == [
        "Fx (N)",
        "Fy (N)",
        "Fz (N)",
        "Mx (N·m)",
        "My (N·m)",
        "Mz (N·m)",
    ]
    assert np.isclose(phase.axes[0].get_lines()[0].get_ydata()[-1], 1.0)  # the ideal ends at 1
