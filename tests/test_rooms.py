"""The experiments of ``sim`` are independent rooms: neither imports the other.

``sim/insertion`` (Kramberger et al. 2016) and ``sim/pushing`` (Girgin and Ugur) share their
study machinery through the modules of ``sim`` itself (:mod:`sim.study`: seeds, parallel runs,
tables, figures; :mod:`sim.scoring_report`: ranks and panels of model selection), never by
importing one another, so a third experiment can be added beside them without importing the
first. The imports are read from the sources with :mod:`ast`: every ``import`` and ``from ...
import`` counts, at module level or inside a function, relative ones resolved.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: the experiment packages, each a room of its own
ROOMS = ("sim.insertion", "sim.pushing")

#: the shared modules the rooms meet in; they import no room
SHARED = ("sim.study", "sim.scoring_report")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _files(package: str) -> list[Path]:
    base = ROOT.joinpath(*package.split("."))
    return sorted(base.rglob("*.py")) if base.is_dir() else [base.with_suffix(".py")]


def imported_modules(path: Path) -> set[str]:
    """Absolute names of every module ``path`` imports (``from a import b``: ``a`` and ``a.b``)."""
    return _imports(path.read_text(), _module_name(path), path.name == "__init__.py")


def _imports(source: str, here: str, is_pkg: bool) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = here.split(".") if is_pkg else here.split(".")[:-1]
                parts = parts[: len(parts) - (node.level - 1)]
                base = ".".join(parts + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            names.add(base)
            names.update(f"{base}.{alias.name}" for alias in node.names)
    return names


def _in(name: str, package: str) -> bool:
    return name == package or name.startswith(package + ".")


@pytest.mark.parametrize(
    ("room", "other"), [(a, b) for a in ROOMS for b in ROOMS if a != b], ids=lambda r: r
)
def test_a_room_imports_nothing_of_another(room, other):
    bad = sorted(
        f"{_module_name(p)} imports {name}"
        for p in _files(room)
        for name in imported_modules(p)
        if _in(name, other)
    )
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("shared", SHARED)
def test_the_shared_modules_import_no_room(shared):
    (path,) = _files(shared)
    bad = sorted(n for n in imported_modules(path) if any(_in(n, r) for r in ROOMS))
    assert not bad, f"{shared} imports {bad}"


def test_the_rooms_meet_in_the_shared_modules():
    """Both rooms use the shared machinery (the test above is not vacuous)."""
    for room in ROOMS:
        used = {n for p in _files(room) for n in imported_modules(p)}
        assert any(_in(n, s) for n in used for s in SHARED), room


def test_the_parser_sees_imports_inside_functions_and_relative_ones():
    source = (
        "import sim.insertion.env\n"
        "from . import tables\n"
        "from ..insertion.runs import run_one\n"
        "def f():\n"
        "    from sim.study import run_parallel\n"
    )
    names = _imports(source, "sim.pushing.experiment", is_pkg=False)
    assert {"sim.insertion.env", "sim.pushing.tables", "sim.insertion.runs", "sim.study"} <= names
    assert "sim.insertion.runs.run_one" in names


def _private(name: str) -> bool:
    """A module or name of ``asm`` with a private part (``asm._checks``, ``asm.x._y``)."""
    parts = name.split(".")
    return parts[0] == "asm" and any(
        p.startswith("_") and not (p.startswith("__") and p.endswith("__")) for p in parts[1:]
    )


def test_sim_imports_no_private_name_of_asm():
    """``sim`` uses ``asm`` through its public modules only (``asm.checks``, ``asm.lazy``, ...)."""
    assert _private("asm._checks") and _private("asm.dmp._run") and _private("asm.phase._x")
    assert not _private("asm.checks.check_scalar") and not _private("asm.__version__")
    bad = sorted(
        f"{_module_name(p)} imports {name}"
        for p in _files("sim")
        for name in imported_modules(p)
        if _private(name)
    )
    assert not bad, "\n".join(bad)
