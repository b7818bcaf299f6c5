"""numba's cache files stay out of the package folders (issue 23, section 1).

A ``.nbi``/``.nbc`` file in ``site-packages/asm/__pycache__`` survives ``pip uninstall``;
the ``asm`` folder it keeps (without ``__init__.py``) then shadows a later editable install
(``ImportError: cannot import name '__version__' from 'asm' (unknown location)``). The
kernels of ``asm._control_kernels`` and ``sim.insertion.kernels`` are cached in
``NUMBA_CACHE_DIR`` or the user's cache folder instead. The whole sequence install, extra,
uninstall, reinstall runs in a temporary venv in ``tests/test_install_sequence.py`` (slow).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import asm
import sim
from asm import _control_kernels as ck


def test_cache_dir_follows_numba_cache_dir_then_xdg(monkeypatch, tmp_path):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))
    assert ck.cache_dir() == str(tmp_path / "numba")
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert ck.cache_dir() == str(tmp_path / "xdg" / "asm" / "numba")
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert ck.cache_dir() == os.path.join(os.path.expanduser("~"), ".cache", "asm", "numba")


_PROBE = """
import json
from asm import _control_kernels as ck
from sim.insertion import kernels as sk
ck._load()
print(json.dumps([ck._cache_dir_of(ck.dmp_step), ck._cache_dir_of(sk.pre_step)]))
"""


@pytest.mark.skipif(not ck.AVAILABLE, reason="numba not installed")
def test_both_kernel_modules_cache_in_the_user_cache_not_the_package(tmp_path):
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path)}
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run(
        [sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True
    )
    paths = [Path(p).resolve() for p in json.loads(out.stdout)]
    packages = [Path(asm.__file__).resolve().parent, Path(sim.__file__).resolve().parent]
    for path in paths:
        assert path.is_relative_to(tmp_path.resolve() / "asm" / "numba")
        assert not any(path.is_relative_to(p) for p in packages)


@pytest.mark.skipif(not ck.AVAILABLE, reason="numba not installed")
def test_other_numba_functions_keep_numbas_default(tmp_path):
    probe = _PROBE.replace("print(", "from numba.core import config\nprint(config.CACHE_DIR, ")
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path)}
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run(
        [sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True
    )
    assert out.stdout.split(" ", 1)[0] == ""  # restored after asm's dispatchers were made
