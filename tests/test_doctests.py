"""The docstrings' examples run, and every public name of ``asm`` has one.

Every module of ``asm`` and ``sim`` whose source holds a ``>>>`` prompt is run as a
doctest (one case per module, ``NORMALIZE_WHITESPACE | ELLIPSIS``), so the numpydoc
``Examples`` sections stay true with the code; a failure shows doctest's own report.

The count: each name in ``asm.__all__`` and in the ``__all__`` of the public modules
(``asm/*.py`` not starting with ``_``, ``asm.dmp``, ``asm.data``, ``asm.preprocessing``)
has an ``Examples`` section. A class or function has it in its own docstring; a constant
(a number, string, tuple or dict, which carries no docstring of its own) is named in an
``Examples`` section of the module whose ``__all__`` lists it: the module's own docstring or
that of one of its public classes and functions.
"""

from __future__ import annotations

import doctest
import importlib
import inspect
import re
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
OPTIONS = doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS
SECTION = re.compile(r"^Examples\n--------\n", re.M)


def _module_name(path: Path) -> str:
    return ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")


def _modules_with_examples() -> list[str]:
    """Modules of asm and sim whose source holds a prompt (no import needed to find them).

    With them their packages: a class a package re-exports under its own name
    (``Demonstration.__module__ == "asm.data"``) is found by doctest in the package only.
    """
    names = {
        _module_name(p)
        for d in ("asm", "sim")
        for p in (ROOT / d).rglob("*.py")
        if ">>> " in p.read_text(encoding="utf-8")
    }
    return sorted(names | {n.rsplit(".", 1)[0] for n in names if "." in n})


MODULES = _modules_with_examples()


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name):
    try:
        module = importlib.import_module(name)
    except ModuleNotFoundError as exc:  # an optional extra (ros, gym, video) not installed
        if exc.name and exc.name.split(".")[0] in ("asm", "sim"):
            raise
        pytest.skip(f"{name} needs {exc.name}")
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=OPTIONS)
    failures = []
    for test in finder.find(module, name):
        report: list[str] = []
        state = np.get_printoptions()
        try:
            result = runner.run(test, out=report.append)
        finally:
            np.set_printoptions(**state)
        if result.failed:
            failures.append("".join(report))
    assert not failures, "\n".join(failures)


def test_the_doctests_are_found():
    """The walk finds the modules of both packages, and a prompt in each is a real test."""
    assert "asm.phase" in MODULES and any(m.startswith("sim.") for m in MODULES)
    finder = doctest.DocTestFinder(exclude_empty=True)
    n_examples = sum(
        len(t.examples) for t in finder.find(importlib.import_module("asm.phase"), "asm.phase")
    )
    assert n_examples > 0


def _public_modules() -> list[str]:
    names = ["asm"]
    for p in sorted((ROOT / "asm").glob("*.py")):
        if not p.name.startswith("_"):
            names.append(f"asm.{p.stem}")
    names += ["asm.dmp", "asm.data", "asm.preprocessing", "asm.registration"]
    return names


def _has_examples(obj) -> bool:
    doc = inspect.getdoc(obj) or ""
    return bool(SECTION.search(doc))


def _examples_text(doc: str | None) -> str:
    doc = inspect.cleandoc(doc or "")
    match = SECTION.search(doc)
    return doc[match.end() :] if match else ""


def public_names_without_examples() -> list[str]:
    """``module.name`` of each public name of asm without an Examples section."""
    missing = []
    for mod_name in _public_modules():
        module = importlib.import_module(mod_name)
        module_examples = _examples_text(module.__doc__) + "".join(
            _examples_text(inspect.getdoc(getattr(module, n)))
            for n in module.__all__
            if inspect.isclass(getattr(module, n)) or inspect.isroutine(getattr(module, n))
        )
        for name in module.__all__:
            obj = getattr(module, name)
            if inspect.isclass(obj) or inspect.isroutine(obj):
                ok = _has_examples(obj)
            else:  # a constant: named in one of its module's Examples
                ok = re.search(rf"\b{re.escape(name)}\b", module_examples) is not None
            if not ok:
                missing.append(f"{mod_name}.{name}")
    return missing


#: Names still without Examples, each with the reason; the list may only shrink: a name
#: given Examples must be removed from it (the test below fails until it is).
PENDING: dict[str, str] = {}


def test_every_public_name_of_asm_has_examples():
    missing = public_names_without_examples()
    new = sorted(set(missing) - set(PENDING))
    assert len(new) == 0, f"{len(new)} public names without Examples: {new}"
    done = sorted(set(PENDING) - set(missing))
    assert not done, f"these have Examples now: remove them from PENDING: {done}"


def test_the_examples_count_sees_a_missing_section():
    """The count itself: a function without the section is missing, one with it is not."""

    def without():
        """Do nothing."""

    def with_examples():
        """Do nothing.

        Examples
        --------
        >>> 1
        1
        """

    assert not _has_examples(without) and _has_examples(with_examples)
