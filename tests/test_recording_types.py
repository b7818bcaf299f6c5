"""asm.preprocessing knows the recordings through asm._recording_types, never asm.data.

``Demonstration.trim/split/to_frame`` and ``DemonstrationLibrary.from_log/wrench_frame`` call
the preprocessing steps; the steps take and return recordings without importing
:mod:`asm.data` (a dependency inversion), so the import graph has no cycle between the two.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from test_import_graph import import_graph

from asm import preprocessing as pp
from asm._recording_types import LibraryBase, RecordingBase, new_library, register_library
from asm.data import Demonstration, DemonstrationLibrary


def _log() -> Demonstration:
    t = np.linspace(0.0, 4.0, 401)  # 100 Hz, two pushes of 10 N
    fz = np.where(((t > 0.5) & (t < 1.5)) | ((t > 2.5) & (t < 3.5)), 10.0, 0.0)
    w = np.column_stack([np.zeros((401, 2)), fz, np.zeros((401, 3))])
    return Demonstration(t, np.zeros((401, 1)), w)


def test_preprocessing_imports_no_module_of_asm_data():
    graph = import_graph()
    edges = [(a, b) for a, bs in graph.items() for b in bs if a.startswith("asm.preprocessing")]
    assert edges and not [e for e in edges if e[1].startswith("asm.data")], edges
    assert "asm._recording_types" in graph["asm.preprocessing._common"]
    assert not [b for b in graph["asm._recording_types"] if b.startswith(("asm.", "sim"))]


def test_importing_preprocessing_alone_loads_no_recording_class():
    code = "import sys, asm.preprocessing; print('asm.data' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_the_two_classes_are_the_bases_only_subclasses():
    assert RecordingBase.__subclasses__() == [Demonstration]
    assert LibraryBase.__subclasses__() == [DemonstrationLibrary]


def test_a_library_from_a_log_is_a_demonstration_library_either_way():
    log = _log()
    windows, params = [(0.4, 1.6), (2.4, 3.6)], [{"depth": 0.1}, {"depth": 0.2}]
    a = pp.library_from_log(log, windows=windows, params=params)
    b = DemonstrationLibrary.from_log(log, windows=windows, params=params)
    assert type(a) is DemonstrationLibrary and type(b) is DemonstrationLibrary
    assert a.param_names == b.param_names == ("depth",)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x.t, y.t)
        np.testing.assert_array_equal(x.wrench, y.wrench)
    assert type(new_library(list(a), ("depth",))) is DemonstrationLibrary


@pytest.mark.parametrize("step", [pp.trim, pp.split_trials, pp.to_frame, pp.wrench_frame])
def test_the_steps_still_refuse_what_is_not_a_recording(step):
    with pytest.raises(ValueError, match="demo: expected a Demonstration"):
        step(np.zeros((3, 7)), *(["tool"] if step is pp.to_frame else []))


def test_only_a_library_base_can_be_registered():
    with pytest.raises(TypeError, match="LibraryBase"):
        register_library(dict)  # type: ignore[arg-type]
    assert type(new_library([_log()])) is DemonstrationLibrary  # the registration is kept
