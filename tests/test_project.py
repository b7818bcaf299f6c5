"""Project-level contracts: layering, README and CI in step."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _readme_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    block = re.search(r"```bash\n(.*?)```", text, re.S)
    assert block, "README must start with a bash block of two commands"
    return [line for line in block.group(1).splitlines() if line.strip()]


def test_readme_starts_with_two_commands():
    cmds = _readme_commands()
    assert len(cmds) == 2
    assert "pip install" in cmds[0] and "asm demo" in cmds[0]
    assert "pip install" in cmds[1] and "pytest" in cmds[1]


def test_ci_runs_the_readme_test_command_verbatim():
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert _readme_commands()[1] in ci


def test_core_package_does_not_import_simulators():
    """Every asm module and every public name loads, and none of them loads a simulator.

    In a fresh interpreter: every module under ``asm/`` is imported and every name of
    ``asm.__all__`` resolved, with nothing swallowed (a broken export or module fails here).
    """
    modules = sorted(
        ".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
        for p in (ROOT / "asm").rglob("*.py")
    )
    code = (
        "import importlib, sys, asm\n"
        f"modules = {modules!r}\n"
        "for m in modules:\n"
        "    importlib.import_module(m)\n"
        "values = [getattr(asm, name) for name in asm.__all__]\n"
        "assert all(v is not None for v in values)\n"
        "bad = [m for m in ('sim', 'mujoco', 'pymunk') if m in sys.modules]\n"
        "assert not bad, bad\n"
        "print(len(modules), len(values))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=False
    )
    assert out.returncode == 0, out.stderr
    n_modules, n_names = map(int, out.stdout.split())
    assert n_modules == len(modules) > 50 and n_names == len(__import__("asm").__all__) > 10


def test_a_broken_export_fails_the_export_check():
    """The check above cannot pass a name that does not resolve (what it used to swallow)."""
    code = "import asm\nasm._EXPORTS['NoSuchName'] = 'asm.phase'\ngetattr(asm, 'NoSuchName')\n"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode != 0 and "NoSuchName" in out.stderr


def test_asm_sources_never_mention_simulator_imports():
    for path in (ROOT / "asm").rglob("*.py"):
        src = path.read_text()
        for mod in ("sim", "mujoco", "pymunk"):
            assert not re.search(rf"^\s*(import|from)\s+{mod}\b", src, re.M), (path, mod)


@pytest.mark.slow
def test_readme_example_runs_and_lwr_beats_nearest(capsys):
    text = (ROOT / "README.md").read_text()
    example = re.findall(r"```python\n(.*?)```", text, re.S)[0]
    exec(compile(example, "README example", "exec"), {})
    out = capsys.readouterr().out
    rmse = {m: float(v) for m, v in re.findall(r"(\w+Regressor) ([0-9.]+) N", out)}
    assert rmse["LWRRBFRegressor"] < rmse["NearestDemoRegressor"]
    assert "bandwidth" in out


def test_every_model_asset_is_packaged_for_a_wheel():
    import fnmatch
    import tomllib

    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert cfg["package-dir"]["sim.models"] == "models"
    patterns = cfg["package-data"]["sim.models"]
    for path in (ROOT / "models").iterdir():
        if path.is_file() and path.name != "__init__.py":
            assert any(fnmatch.fnmatch(path.name, p) for p in patterns), path.name
    from sim.models import model_path

    assert model_path("lwr4.xml").is_file()
