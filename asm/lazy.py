"""Lazy public names for a package: import a module only when one of its names is asked for.

Used by ``asm/__init__.py``, ``sim/__init__.py`` and ``sim/gym/__init__.py`` so that
importing any of them stays cheap (no scikit-learn, hmmlearn, MuJoCo or pymunk until a name
that needs them is used).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any

__all__ = ["lazy_exports"]


def lazy_exports(
    package: str, exports: dict[str, str], namespace: dict[str, Any]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """Build a package's module-level ``__getattr__`` and ``__dir__`` (PEP 562).

    Parameters
    ----------
    package : str
        The package's name, used in the error message for an unknown attribute.
    exports : dict of str to str
        Public name -> the module that defines it.
    namespace : dict
        The package's ``globals()``; a name once loaded is cached there.

    Returns
    -------
    getattr_, dir_ : callables
        ``__getattr__(name)`` and ``__dir__()`` for the package; ``dir()`` lists only the
        public names.

    Examples
    --------
    >>> g, d = lazy_exports("demo", {"sqrt": "math"}, {})
    >>> g("sqrt")(9.0)
    3.0
    >>> d()
    ['sqrt']
    """

    def getattr_(name: str) -> Any:
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module), name)
        namespace[name] = value
        return value

    def dir_() -> list[str]:
        return sorted(exports)

    return getattr_, dir_
