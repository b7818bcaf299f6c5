"""The house stays in order: size limits, packaging that matches the code, papers by name.

Limits (ARCHITECTURE.md): a module at most 600 lines, a function at most 100, a class at
most 450, in the shipped packages (asm, sim).
"""

import ast
import re
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SOURCES = sorted(p for d in ("asm", "sim") for p in (ROOT / d).rglob("*.py"))
MAX_MODULE, MAX_FUNCTION, MAX_CLASS = 600, 100, 450


def _spans(tree: ast.AST, kinds: tuple[type, ...]) -> list[tuple[str, int]]:
    return [
        (node.name, node.end_lineno - node.lineno + 1)
        for node in ast.walk(tree)
        if isinstance(node, kinds)
    ]


@pytest.mark.parametrize("path", SOURCES, ids=[str(p.relative_to(ROOT)) for p in SOURCES])
def test_size_limits(path):
    text = path.read_text()
    assert len(text.splitlines()) <= MAX_MODULE, f"{path.name}: {len(text.splitlines())} lines"
    tree = ast.parse(text)
    long_functions = [
        s for s in _spans(tree, (ast.FunctionDef, ast.AsyncFunctionDef)) if s[1] > MAX_FUNCTION
    ]
    assert not long_functions, long_functions
    long_classes = [s for s in _spans(tree, (ast.ClassDef,)) if s[1] > MAX_CLASS]
    assert not long_classes, long_classes


def test_the_limits_are_measured():
    """The measure itself: a made-up 3-line function and 5-line class."""
    tree = ast.parse("class A:\n    x = 1\n\n    def f(self):\n        return 1\n")
    assert _spans(tree, (ast.ClassDef,)) == [("A", 5)]
    assert _spans(tree, (ast.FunctionDef,)) == [("f", 2)]


def test_every_package_is_in_the_wheel():
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(cfg["packages"])
    found = {
        ".".join(p.parent.relative_to(ROOT).parts)
        for d in ("asm", "sim")
        for p in (ROOT / d).rglob("__init__.py")
    }
    assert found <= listed, sorted(found - listed)


LABEL = re.compile(r"seed[ _-]?0\d\d", re.I)
TEXTS = sorted(
    p
    for pattern in ("*.py", "*.md", "*.ipynb", "*.xml", "*.toml")
    for p in ROOT.rglob(pattern)
    if not any(part.startswith(".") for part in p.relative_to(ROOT).parts)
    and p.name != "test_house.py"
)


def test_papers_are_cited_by_name_not_by_storage_label():
    found = [
        f"{p.relative_to(ROOT)}:{i}"
        for p in TEXTS
        for i, line in enumerate(p.read_text(errors="replace").splitlines(), 1)
        if LABEL.search(line)
    ]
    assert not found, found[:20]


def test_every_model_file_has_its_own_readme():
    # Menagerie's habit: a README per model, beside its MJCF files (models/README_<robot>.md,
    # the robot being the file name's first word), naming the file it documents
    xmls = sorted((ROOT / "models").glob("*.xml"))
    assert {p.name for p in xmls} >= {"lwr4.xml", "ur5.xml", "baxter_arm.xml"}
    for xml in xmls:
        readme = ROOT / "models" / f"README_{xml.stem.split('_')[0]}.md"
        assert readme.is_file(), f"{xml.name}: no {readme.name}"
        assert xml.name in readme.read_text(encoding="utf-8"), f"{readme.name} omits {xml.name}"
