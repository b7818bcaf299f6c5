"""One way to call each kind of thing (ARCHITECTURE.md): the experiment and study functions'
``n_jobs``, ``out``, ``quiet`` and depth keywords, read from their signatures."""

from __future__ import annotations

import importlib
import inspect
import warnings

import pytest

from sim.study import renamed

#: the experiment and study functions of sim
FUNCTIONS = [
    "sim.pushing.experiment:run_pushing_experiment",
    "sim.pushing.experiment:run_conditions",
    "sim.pushing.sensitivity:run_pushing_sensitivity",
    "sim.pushing.variance:run_pushing_variance",
    "sim.pushing.model_selection:pushing_model_selection",
    "sim.insertion.experiment:run_insertion_experiment",
    "sim.insertion.sensitivity:run_insertion_sensitivity",
    "sim.insertion.growth:run_growth",
    "sim.insertion.variance:run_insertion_variance",
    "sim.insertion.phase_gain:sweep_phase_gain",
    "sim.insertion.recording_comparison:compare_recordings",
    "sim.insertion.scoring:closed_loop_model_selection",
    "sim.insertion.ilc_displaced:displaced_ilc",
    "sim.insertion.demonstrator:record_library",
    "sim.variance_study:run_variance_comparison",
    "sim.reproduce:run_reproduce",
    "sim.demos.pipeline:run",
]
#: the old names still taken, with a FutureWarning
DEPRECATED = {"depths", "heldout_depths", "progress"}


def _signature(path: str) -> inspect.Signature:
    module, name = path.split(":")
    return inspect.signature(getattr(importlib.import_module(module), name))


@pytest.mark.parametrize("path", FUNCTIONS)
def test_the_shared_keywords_have_the_house_defaults(path):
    params = _signature(path).parameters
    assert params["n_jobs"].default == 1
    if "out" in params and params["out"].default is not inspect.Parameter.empty:
        assert params["out"].default is None
    if "quiet" in params:
        assert isinstance(params["quiet"].default, bool)
    for old in DEPRECATED & set(params):
        if path.endswith("record_library") and old == "depths":
            continue  # its one list of depths: the library's (ARCHITECTURE.md)
        assert params[old].default is None, f"{path}: {old}= is only the deprecated alias"


def test_a_renamed_keyword_warns_and_refuses_both_names():
    with pytest.warns(FutureWarning, match="depths= is renamed eval_depths="):
        assert renamed((0.1,), None, "depths", "eval_depths") == (0.1,)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert renamed(None, (0.2,), "depths", "eval_depths") == (0.2,)
    with pytest.raises(TypeError, match="eval_depths: given twice"):
        renamed((0.1,), (0.2,), "depths", "eval_depths")


def test_the_old_spellings_still_run(tmp_path):
    from sim.insertion.variance import run_insertion_variance

    with pytest.warns(FutureWarning, match="eval_depths"):
        rows = run_insertion_variance(
            1, library_depths=(0.12, 0.08), depths=(0.10,), variants=("constant",)
        )
    assert {r["depth_cm"] for r in rows} == {10.0}
