"""Install, install with an extra, uninstall, reinstall editable: ``asm`` still runs (slow).

Issue 23: following the README's extras (``pip install ".[fast]"``) replaced the editable
install; numba's cache files, written into ``site-packages/asm/__pycache__``, survived
``pip uninstall`` and the ``asm`` folder they kept broke the next ``pip install -e .``
(``ImportError: cannot import name '__version__' from 'asm' (unknown location)``).

The sequence runs in a temporary venv: the project is installed from a copy of this
checkout with ``--no-deps --no-build-isolation`` (the venv gets setuptools >= 77 from pip's
configured index, a local mirror on this project's machines; without it the test skips),
and the venv sees this
environment's dependencies (numpy, numba, setuptools, ...) through a folder of links that
leaves out ``asm``, ``sim`` and their install records, so nothing of this environment's own
install is touched. The kernels are compiled in between (the user cache is a temporary
folder), so numba writes its cache files where it did before.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sysconfig
import venv
from pathlib import Path

import pytest

from asm import _control_kernels as ck

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow

#: compiles a scalar LWR-RBF profile kernel (numba writes its cache files)
_COMPILE = (
    "from asm import LWRRBFRegressor; from asm.synthetic import make_insertion_like_library; "
    "X, y, _ = make_insertion_like_library(random_state=0); "
    "print(float(LWRRBFRegressor().fit(X, y).profile([0.1])(0.5)[0]))"
)


def _copy_checkout(dst: Path) -> Path:
    for name in ("asm", "sim", "models"):
        shutil.copytree(ROOT / name, dst / name, ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, dst / name)
    return dst


def _deps_folder(dst: Path) -> Path:
    """Links to this environment's packages, without asm, sim and their install records."""
    site = Path(sysconfig.get_paths()["purelib"])
    dst.mkdir()
    for entry in site.iterdir():
        name = entry.name.lower()
        if name.startswith(("asm", "sim", "__editable__", "pip", "setuptools", "wheel")):
            continue
        if name.endswith(".pth") or name.startswith(("pkg_resources", "_distutils_hack")):
            continue
        (dst / entry.name).symlink_to(entry)
    return dst


def _run(cmd: list[str], env: dict | None, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True, timeout=600)


@pytest.mark.skipif(not ck.AVAILABLE, reason="numba not installed: nothing is cached")
def test_install_extra_uninstall_reinstall_keeps_asm_working(tmp_path):
    (tmp_path / "src").mkdir()
    src = _copy_checkout(tmp_path / "src")
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    py = env_dir / "bin" / "python"
    site = Path(
        subprocess.check_output(
            [py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], text=True
        ).strip()
    )
    # pyproject.toml needs setuptools >= 77 to build, newer than the one venv bundles: from
    # pip's configured index or cache (a local mirror here and on CI), else the test skips
    build = _run([str(py), "-m", "pip", "install", "-q", "setuptools>=77", "wheel"], None, tmp_path)
    if build.returncode != 0:
        pytest.skip(f"setuptools>=77 not installable offline: {build.stderr[-300:]}")
    (site / "asm_test_deps.pth").write_text(f"{_deps_folder(tmp_path / 'deps')}\n")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "NUMBA_CACHE_DIR")}
    env |= {"XDG_CACHE_HOME": str(tmp_path / "cache"), "PIP_NO_INDEX": "1"}
    pip = [str(py), "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation"]
    work = tmp_path  # not the checkout: nothing is imported from the current folder

    def ok(cmd):
        done = _run(cmd, env, work)
        assert done.returncode == 0, f"{cmd}\n{done.stdout[-1500:]}\n{done.stderr[-3000:]}"
        return done

    ok([*pip, str(src)])  # install
    ok([str(py), "-c", _COMPILE])  # the kernels compile and cache
    ok([*pip, "--force-reinstall", f"{src}[fast]"])  # the README's extra, not editable
    ok([str(py), "-c", _COMPILE])
    cached = list((tmp_path / "cache" / "asm" / "numba").rglob("*.nbi"))
    stray = list(site.rglob("*.nbi"))
    ok([str(py), "-m", "pip", "uninstall", "-y", "-q", "asm"])
    left = [p.name for p in (site / "asm", site / "sim") if p.exists()]
    ok([*pip, "-e", str(src)])  # reinstall, editable
    version = _run([str(env_dir / "bin" / "asm"), "--version"], env, work)
    assert (version.returncode, version.stdout.strip()) == (0, "asm 0.1.0"), version.stderr
    where = ok([str(py), "-c", "import asm; print(asm.__file__)"]).stdout.strip()
    assert Path(where).resolve() == (src / "asm" / "__init__.py").resolve()
    assert not left, f"pip uninstall left {left} in site-packages"
    assert cached and not stray, "numba caches in the user cache, never in site-packages"
