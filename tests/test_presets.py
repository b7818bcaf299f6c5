"""The one table of model presets (asm.registry.PRESETS) and who builds from it."""

from __future__ import annotations

import pytest

from asm.registry import MODELS, PRESETS, Preset, make_model, make_preset, preset_names


def _params(est) -> dict:
    return {k: repr(v) for k, v in est.get_params(deep=True).items()}


@pytest.mark.parametrize("name", preset_names())
def test_every_preset_builds_its_model_with_its_params(name):
    preset = PRESETS[name]
    est = make_preset(name)
    assert type(est) is type(make_model(preset.model))
    for key, value in preset.params.items():
        got = est.get_params()[key]
        if isinstance(value, Preset):
            assert _params(got) == _params(value.build())
        else:
            assert got == value


def test_every_model_has_a_preset_of_its_name():
    assert set(MODELS) <= set(PRESETS)
    assert all(p.model in MODELS for p in PRESETS.values())


def test_aliases_case_and_overrides():
    assert _params(make_preset("GMR")) == _params(make_preset("interp-gmr"))
    est = make_preset("interp_gmr", n_states=4, random_state=3)
    assert (est.n_states, est.random_state, est.out_of_range) == (4, 3, "clamp")
    with pytest.raises(ValueError, match="unknown preset 'lwr:nope'"):
        make_preset("lwr:nope")
    with pytest.raises(ValueError, match="unknown model"):
        make_preset("nope")
    with pytest.raises(ValueError, match="has no hyper-parameter"):
        make_preset("lwr", bandwith=0.03)


def test_the_table_is_read_only_and_builds_fresh_estimators():
    with pytest.raises(TypeError):
        PRESETS["lwr"].params["out_of_range"] = "raise"  # type: ignore[index]
    a, b = make_preset("lwr-registered"), make_preset("lwr-registered")
    assert a is not b and a.base is not b.base


def test_the_experiments_build_from_the_presets():
    from sim.insertion.methods import METHODS, PRESET_OF, make_method_model
    from sim.insertion.scoring import method_model
    from sim.pushing.model_selection import selection_model

    for m in METHODS:
        assert _params(make_method_model(m)) == _params(make_preset(PRESET_OF[m]))
    for name in MODELS:
        assert _params(method_model(name)) == _params(selection_model(name))
        assert _params(method_model(name)) == _params(make_preset(name))


def test_a_model_without_a_preset_is_built_with_its_class_defaults(monkeypatch):
    monkeypatch.setitem(MODELS, "nearest-2", MODELS["nearest"])
    assert "nearest-2" not in PRESETS
    assert _params(make_preset("nearest-2")) == _params(make_model("nearest"))
