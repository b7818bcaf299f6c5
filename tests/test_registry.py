"""The model registry: every name builds a working estimator; aliases resolve to one class."""

from __future__ import annotations

import numpy as np
import pytest

from asm import registry
from asm.registry import ALIASES, MODELS, canonical_name, make_model, model_class, model_names
from asm.synthetic import insertion_like_wrench, make_insertion_like_library

DEPTHS = [0.16, 0.12, 0.08]


@pytest.fixture(scope="module")
def table():
    return make_insertion_like_library(DEPTHS, n_samples=60)


FAST = {"hmm-gmr": {"n_states": 4, "random_state": 0}, "interp-gmr": {"n_states": 4}}


@pytest.mark.parametrize("name", model_names(aliases=True))
def test_every_name_fits_and_predicts_the_synthetic_truth(name, table):
    X, y, _ = table
    model = make_model(name, **FAST.get(canonical_name(name), {}))
    model.fit(X, y)
    rows = X[:, 0] == 0.12  # a library depth: every model reproduces its recording
    pred = model.predict(X[rows])
    assert pred.shape == y[rows].shape
    truth = insertion_like_wrench(0.12, X[rows, 1])
    rmse = float(np.sqrt(np.mean((pred - truth) ** 2)))
    assert rmse < 0.6 * float(np.std(truth))  # far better than predicting the mean


@pytest.mark.parametrize(("alias", "canonical"), sorted(ALIASES.items()))
def test_alias_builds_the_canonical_class(alias, canonical):
    assert canonical_name(alias) == canonical
    assert type(make_model(alias)) is type(make_model(canonical)) is model_class(canonical)


@pytest.mark.parametrize("spelling", ["interp_gmr", "Interp-GMR", " gmr ", "HMM_GMR"])
def test_case_and_underscores_are_folded(spelling):
    assert canonical_name(spelling) in MODELS


def test_one_class_per_canonical_name():
    classes = [model_class(n) for n in MODELS]
    assert len(set(classes)) == len(classes) == len(MODELS)
    assert "lwr-registered" in MODELS  # the registered LWR beside the papers' five


def test_params_are_passed_and_checked():
    m = make_model("lwr", bandwidth=0.03, out_of_range="nearest")
    assert m.get_params()["bandwidth"] == 0.03
    assert m.get_params()["out_of_range"] == "nearest"
    with pytest.raises(ValueError, match=r"params: lwr \(LWRRBFRegressor\).*'bandwith'.*bandwidth"):
        make_model("lwr", bandwith=0.03)


@pytest.mark.parametrize("bad", ["lwr2", "", "gauss", 3, None])
def test_unknown_name_lists_the_valid_ones(bad):
    with pytest.raises(ValueError, match="name:") as info:
        make_model(bad)
    if isinstance(bad, str):
        for n in MODELS:
            assert n in str(info.value)


def test_aliases_never_shadow_a_canonical_name():
    assert not set(ALIASES) & set(MODELS)
    assert set(ALIASES.values()) <= set(MODELS)


def test_the_public_names_are_exported_and_defined():
    used = {"ALIASES", "MODELS", "canonical_name", "make_model", "model_class", "model_names"}
    assert used <= set(registry.__all__)  # what this file imports is public
    missing = [n for n in registry.__all__ if not hasattr(registry, n)]
    assert not missing, missing
