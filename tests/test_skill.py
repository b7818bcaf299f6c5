"""Skill: a movement plus its sensory model at fixed task parameters."""

from __future__ import annotations

import joblib
import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

from asm import load, save
from asm.baselines import NearestDemoRegressor
from asm.dmp import CartesianDMP
from asm.generalization import MovementGeneralizer
from asm.lwr_rbf import LWRRBFRegressor
from asm.skill import Skill
from asm.synthetic import insertion_like_wrench, make_insertion_like_demonstrations


@pytest.fixture(scope="module")
def library():
    return make_insertion_like_demonstrations(n_samples=150)


@pytest.fixture(scope="module")
def skill(library):
    return Skill.from_library(
        library, [0.11], movement=MovementGeneralizer(dmp=CartesianDMP(n_basis=30))
    )


def test_from_library_generalizes_movement_and_wrench(skill, library):
    assert isinstance(skill.dmp, CartesianDMP)
    assert skill.dmp.tau_ == pytest.approx(2.0 + 10.0 * 0.11)
    assert isinstance(skill.sensory_model, LWRRBFRegressor)
    # the default sensory model shares the DMP's phase constant
    assert skill.sensory_model.alpha_x == skill.dmp.alpha_x
    assert skill.sensory_model.overlap == skill.dmp.overlap
    s = np.linspace(0, 1, 101)
    expected = skill.expected_wrench(s)
    assert expected.shape == (101, 6)
    np.testing.assert_array_equal(expected, skill.sensory_model.profile([0.11])(s))
    np.testing.assert_allclose(skill.expected_wrench(0.4), expected[40], rtol=1e-12)
    # the unseen depth's wrench is recovered well (its Fz is linear in depth)
    truth = insertion_like_wrench(0.11, s)
    np.testing.assert_allclose(expected[:, 2], truth[:, 2], atol=0.05)
    assert np.sqrt(np.mean((expected - truth) ** 2)) < 0.05


def test_explicit_parts(library):
    X, y, _ = library.to_table()
    model = NearestDemoRegressor().fit(X, y)
    gen = MovementGeneralizer(dmp=CartesianDMP(n_basis=30)).fit(library)
    sk = Skill(gen, model, [0.09])
    np.testing.assert_allclose(sk.dmp.to_vector(), gen.generalize([0.09]).to_vector())
    dmp = gen.dmps_[0]
    sk2 = Skill(dmp, model, [0.16])
    assert sk2.dmp is dmp
    np.testing.assert_array_equal(sk2.expected_wrench(0.5), model.profile([0.16])(0.5))
    assert "NearestDemoRegressor" in repr(sk2)


def test_bad_input_is_named(library):
    X, y, _ = library.to_table()
    model = LWRRBFRegressor(n_basis=20).fit(X, y)
    gen = MovementGeneralizer(dmp=CartesianDMP(n_basis=30)).fit(library)
    with pytest.raises(NotFittedError):
        Skill(gen, LWRRBFRegressor(), [0.1])
    with pytest.raises(ValueError, match="params"):
        Skill(gen, model, [0.1, 0.2])
    with pytest.raises(ValueError, match="params"):
        Skill(gen, model, [np.nan])
    with pytest.raises(ValueError, match="movement"):
        Skill("a movement", model, [0.1])
    with pytest.raises(ValueError, match="sensory_model"):
        Skill(gen, object(), [0.1])
    with pytest.raises(NotFittedError):
        Skill(CartesianDMP(), model, [0.1])


def test_save_load_and_joblib(skill, tmp_path):
    s = np.linspace(0, 1, 21)
    save(skill, tmp_path / "skill.npz")
    loaded = load(tmp_path / "skill.npz")
    assert isinstance(loaded, Skill)
    np.testing.assert_array_equal(loaded.params, skill.params)
    np.testing.assert_allclose(loaded.expected_wrench(s), skill.expected_wrench(s), atol=1e-12)
    np.testing.assert_allclose(loaded.dmp.rollout(), skill.dmp.rollout(), atol=1e-12)
    joblib.dump(skill, tmp_path / "skill.joblib")
    again = joblib.load(tmp_path / "skill.joblib")
    np.testing.assert_allclose(again.expected_wrench(s), skill.expected_wrench(s), atol=1e-12)
