"""The import graph of ``asm`` and ``sim`` has no cycle.

The graph is built from the sources with :mod:`ast`, not by importing them: every ``import``
and ``from ... import`` statement counts, at module level or inside a function (an import
moved into a function to dodge a cycle is still a cycle of the design), and so does
``importlib.import_module("...")`` with a literal name. Imports under ``if TYPE_CHECKING:``
are left out: they are never executed (annotations only, the standard idiom for a type that
would otherwise be a cycle). ``from package import name`` points
to the module ``package.name`` when that file exists; a name a package exports lazily
(its ``_EXPORTS`` table, :mod:`asm._lazy`) points to the module the table names. Importing
``a.b.c`` from outside the package ``a.b`` is also an edge to ``a.b`` (its ``__init__`` runs
first); from inside it is not (the package is then already being imported).
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("asm", "sim")

#: Edges of the cycles another change removes; each entry names the change. The test fails
#: when an edge listed here is no longer in the graph or on a cycle, so the list cannot go
#: stale. Empty: asm.preprocessing knows the recordings through asm._recording_types, so
#: asm.data -> asm.preprocessing is the one direction between the two.
ALLOWED: dict[tuple[str, str], str] = {}


def _module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules(root: Path) -> dict[str, Path]:
    return {_module_name(p, root): p for d in PACKAGES for p in sorted((root / d).rglob("*.py"))}


def _lazy_exports(tree: ast.Module) -> dict[str, str]:
    """The literal ``_EXPORTS = {name: module}`` table of a package, if it has one."""
    for node in tree.body:
        target = node.target if isinstance(node, ast.AnnAssign) else None
        if isinstance(node, ast.Assign) and len(node.targets) == 1:
            target = node.targets[0]
        if isinstance(target, ast.Name) and target.id == "_EXPORTS" and node.value is not None:
            table = ast.literal_eval(node.value)
            return {k: v for k, v in table.items() if isinstance(v, str)}
    return {}


def _resolve(base: str, level: int, module: str | None, here: str, is_pkg: bool) -> str:
    """Absolute name of the module of ``from <level dots><module> import ...`` in ``here``."""
    if level == 0:
        return module or base
    parts = here.split(".") if is_pkg else here.split(".")[:-1]
    parts = parts[: len(parts) - (level - 1)]
    return ".".join(parts + ([module] if module else []))


def _is_type_checking(test: ast.expr) -> bool:
    """``if TYPE_CHECKING:`` or ``if typing.TYPE_CHECKING:``."""
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _targets(name: str, path: Path, modules: dict[str, Path], exports) -> set[str]:
    """The modules of ``asm`` and ``sim`` that the module ``name`` imports."""
    tree = ast.parse(path.read_text(), str(path))
    is_pkg = path.name == "__init__.py"
    found: set[str] = set()

    def add(mod: str) -> None:
        # the longest prefix that is one of our modules (``asm.dmp.DMP`` -> ``asm.dmp``)
        parts = mod.split(".")
        while parts and ".".join(parts) not in modules:
            parts.pop()
        if not parts or parts[0] not in PACKAGES:
            return
        found.add(".".join(parts))
        # importing ``a.b.c`` runs ``a.b``'s __init__ first, unless ``name`` is inside ``a.b``
        # (then that package is already being imported)
        for k in range(1, len(parts)):
            package = ".".join(parts[:k])
            if not (name == package or name.startswith(package + ".")):
                found.add(package)

    typing_only = {
        id(n)
        for block in ast.walk(tree)
        if isinstance(block, ast.If) and _is_type_checking(block.test)
        for stmt in block.body
        for n in ast.walk(stmt)
    }
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(alias.name)
        elif isinstance(node, ast.ImportFrom):
            mod = _resolve("", node.level, node.module, name, is_pkg)
            for alias in node.names:
                sub = f"{mod}.{alias.name}"
                if sub in modules:
                    add(sub)
                elif alias.name in exports.get(mod, {}):
                    add(exports[mod][alias.name])
                else:
                    add(mod)
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute | ast.Name)
            and getattr(node.func, "attr", getattr(node.func, "id", None)) == "import_module"
            and node.args
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
        ):
            add(node.args[0].value)
    found.discard(name)
    return found


def import_graph(root: Path = ROOT) -> dict[str, set[str]]:
    """Map every module of ``asm`` and ``sim`` under ``root`` to the set of those it imports."""
    modules = _modules(root)
    exports = {
        n: _lazy_exports(ast.parse(p.read_text()))
        for n, p in modules.items()
        if p.name == "__init__.py"
    }
    return {n: _targets(n, p, modules, exports) for n, p in modules.items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """Return one cycle ``[a, b, ..., a]`` of ``graph``, or None (iterative depth-first)."""
    colour = dict.fromkeys(graph, 0)  # 0 unseen, 1 on the current path, 2 done
    for root in sorted(graph):
        if colour[root]:
            continue
        path = [root]
        stack = [iter(sorted(graph[root]))]
        colour[root] = 1
        while stack:
            nxt = next(stack[-1], None)
            if nxt is None:
                colour[path.pop()] = 2
                stack.pop()
            elif colour.get(nxt, 2) == 1:
                return [*path[path.index(nxt) :], nxt]
            elif colour.get(nxt) == 0:
                colour[nxt] = 1
                path.append(nxt)
                stack.append(iter(sorted(graph[nxt])))
    return None


def _reaches(graph: dict[str, set[str]], start: str, goal: str) -> bool:
    """Whether ``goal`` can be reached from ``start`` along the edges of ``graph``."""
    seen, todo = {start}, [start]
    while todo:
        for nxt in graph.get(todo.pop(), ()):
            if nxt == goal:
                return True
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return False


def test_the_import_graph_has_no_cycle():
    graph = import_graph()
    for (a, b), why in ALLOWED.items():
        assert b in graph[a] and _reaches(graph, b, a), (
            f"the allowed edge {a} -> {b} ({why}) is gone or on no cycle: delete it"
        )
    for a, b in ALLOWED:
        graph[a].discard(b)
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_graph_sees_every_kind_of_import():
    """Known edges of the sources, one of each kind the builder must see."""
    graph = import_graph()
    assert "asm._checks" in graph["asm.admittance"]  # from asm._checks import ...
    assert "asm.dmp._base" in graph["asm.dmp._cartesian"]  # a sub-module of a package
    assert "asm.dmp" in graph["asm.generalization"]  # importlib.import_module("asm.dmp")
    assert "asm._lazy" in graph["asm"]  # a package's own __init__
    assert "asm.dmp" in graph["asm.generalization"]  # the package of asm.dmp._x, from outside
    assert "asm.dmp" not in graph["asm.dmp._base"]  # ... but not from inside


def test_the_cycle_finder_finds_a_known_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None
    assert find_cycle({"a": {"a"}}) == ["a", "a"]


def test_a_function_level_import_is_an_edge(tmp_path):
    """An import inside a function counts; a relative import resolves against its package."""
    pkg = tmp_path / "asm"
    pkg.mkdir()
    (pkg / "__init__.py").write_text('_EXPORTS = {"Thing": "asm.b"}\n')
    (pkg / "a.py").write_text("def f():\n    from asm import Thing\n")
    (pkg / "b.py").write_text("from . import c\n")
    (pkg / "c.py").write_text("import asm.a\n")
    graph = import_graph(tmp_path)
    assert graph["asm.a"] == {"asm.b"}
    assert graph["asm.b"] == {"asm.c"}
    assert find_cycle(graph) == ["asm.a", "asm.b", "asm.c", "asm.a"]
