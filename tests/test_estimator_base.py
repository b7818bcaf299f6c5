"""One estimator base for the five sensory models: the same checks, attributes, rule and state.

Every model of :mod:`asm.registry` is a ``ProfileRegressorBase``: the same fitted attributes
(with known values for a known table), the same error for the same bad input, one
``profile(params)`` rule, ``feature_names_in_`` kept through ``asm.save`` / ``asm.load``.
"""

import re
import warnings

import numpy as np
import pyarrow as pa
import pytest

from asm import load, save
from asm._profile_base import ProfileRegressorBase, check_task_params
from asm.registry import make_model, model_names
from asm.synthetic import make_insertion_like_library

SMALL = {"lwr": {"n_basis": 8}, "hmm-gmr": {"n_states": 3, "n_iter": 10, "random_state": 0}}
SMALL["interp-gmr"] = SMALL["hmm-gmr"]


def _model(name):
    return make_model(name, **SMALL.get(name, {}))


def _fit(name, X, y):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # e.g. HMM convergence on a 10-iteration cap
        return _model(name).fit(X, y)


@pytest.fixture(scope="module")
def table():
    X, y, _ = make_insertion_like_library([0.04, 0.08, 0.12], n_samples=40)
    return X, y[:, :4]


@pytest.mark.parametrize("name", model_names())
def test_one_base_and_the_same_fitted_attributes(name, table):
    X, y = table
    est = _fit(name, X, y)
    assert isinstance(est, ProfileRegressorBase)
    assert (est.n_features_in_, est.n_params_, est.n_outputs_, est.n_recordings_) == (2, 1, 4, 3)
    names = pa.table({"depth_m": X[:, 0], "s": X[:, 1]})
    named = _fit(name, names, y)
    assert named.feature_names_in_.tolist() == ["depth_m", "s"]


@pytest.mark.parametrize("name", model_names())
def test_feature_names_survive_save_and_load(name, table, tmp_path):
    X, y = table
    est = _fit(name, pa.table({"depth_m": X[:, 0], "s": X[:, 1]}), y)
    save(est, tmp_path / "m.npz")
    back = load(tmp_path / "m.npz")
    assert back.feature_names_in_.tolist() == ["depth_m", "s"]
    assert (back.n_params_, back.n_outputs_, back.n_recordings_) == (1, 4, 3)
    q = pa.table({"depth_m": np.full(5, 0.08), "s": np.linspace(0, 1, 5)})
    np.testing.assert_array_equal(back.predict(q), est.predict(q))
    with pytest.warns(UserWarning, match="feature names"):  # scikit-learn's own check
        back.predict(np.column_stack([np.full(5, 0.08), np.linspace(0, 1, 5)]))


@pytest.mark.parametrize("name", model_names())
def test_one_profile_rule(name, table):
    X, y = table
    est = _fit(name, X, y)
    p = est.profile([0.08])(np.linspace(0, 1, 5))
    assert p.shape == (5, 4)
    for bad, got in ((None, "none \\(None\\)"), ((), "0"), ([0.08, 1.0], "2")):
        with pytest.raises(
            ValueError, match=f"params: expected 1 task parameter\\(s\\) as seen in fit, got {got}$"
        ):
            est.profile(bad)
    with pytest.raises(ValueError, match="params: expected finite task parameters"):
        est.profile([np.nan])
    with pytest.raises(ValueError, match="params: expected real task parameters"):
        est.profile(["deep"])


@pytest.mark.parametrize("name", [n for n in model_names() if n != "interp-gmr"])
def test_none_and_empty_mean_no_task_parameters(name, table):
    X, y = table
    X0 = X[:, 1:]  # progress only: recordings start where s goes back
    est = _fit(name, X0, y)
    assert est.n_params_ == 0
    s = np.linspace(0, 1, 7)
    np.testing.assert_array_equal(est.profile(None)(s), est.profile()(s))
    np.testing.assert_array_equal(est.profile(None)(s), est.profile([])(s))
    np.testing.assert_array_equal(est.profile(None)(s), est.predict(s[:, None]))


BAD_INPUT = [
    ("y is None", lambda X, y: (X, None), "y: .* requires y to be passed"),
    ("rows", lambda X, y: (X, y[:-1]), "y: expected 120 rows to match X, got 119"),
    (
        "NaN",
        lambda X, y: (np.where(np.arange(X.size).reshape(X.shape) == 3, np.nan, X), y),
        "X: Input X contains NaN",
    ),
    (
        "s > 1",
        lambda X, y: (X * [1, 2], y),
        "X\\[:, -1\\] \\(progress s\\): progress must lie in \\[0, 1\\]",
    ),
    ("complex", lambda X, y: (X + 0j, y), "X: Complex data not supported"),
]


@pytest.mark.parametrize("case", BAD_INPUT, ids=[c[0] for c in BAD_INPUT])
def test_the_same_error_for_the_same_bad_input(case, table):
    X, y = table
    _, make, pattern = case
    Xb, yb = make(X, y)
    messages = set()
    for name in model_names():
        with pytest.raises(ValueError, match=pattern) as err:
            _model(name).fit(Xb, yb)
        messages.add(re.sub(r"\w+Regressor", "<model>", str(err.value)))
    assert len(messages) == 1, messages


def test_the_task_parameter_check_is_shared_with_movement_generalization():
    from asm.generalization import MovementGeneralizer
    from asm.synthetic import make_insertion_like_demonstrations

    gen = MovementGeneralizer().fit(make_insertion_like_demonstrations([0.05, 0.1], n_samples=50))
    for bad in (None, [0.05, 0.1], [np.inf]):
        with pytest.raises(ValueError) as ours:
            gen.predict_vector(bad)
        with pytest.raises(ValueError) as shared:
            check_task_params(bad, 1)
        assert str(ours.value) == str(shared.value)


ESTIMATOR_MODULES = [
    "_profile_base",
    "lwr_rbf",
    "_lwr_spread",
    "_rbf_coverage",
    "_rbf_encoding",
    "hmm_gmr",
    "interpolated_gmr",
    "baselines",
    "generalization",
    "_splitters",
    "_loaded_state",
]


@pytest.mark.parametrize("name", ESTIMATOR_MODULES)
def test_no_import_inside_a_function_and_no_cycle_through_lwr_rbf(name):
    import ast
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "asm" / f"{name}.py"
    tree = ast.parse(path.read_text())
    inner = [
        node.lineno
        for fn in ast.walk(tree)
        if isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef)
        for node in ast.walk(fn)
        if isinstance(node, ast.Import | ast.ImportFrom)
    ]
    assert not inner, f"{name}.py imports inside a function at lines {inner}"
    if name != "lwr_rbf":  # lwr_rbf imports its parts; none of them imports it back
        imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        assert "asm.lwr_rbf" not in imported
