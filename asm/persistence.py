"""Saving and loading fitted models, skills and DMPs as plain data (no pickle).

The file is a single ``.npz`` archive written with ``allow_pickle=False``: the numeric state as
named arrays and, under the key ``__meta__``, a JSON document with the schema version, the
object's class and its JSON-serialisable state (hyper-parameters, names, units). Loading
validates the file like user input: an unknown schema version, a class outside :mod:`asm`, or a
missing or malformed array raises a :class:`ValueError` naming the problem.

Any class can take part by implementing the state protocol::

    def _get_state(self) -> tuple[dict[str, np.ndarray], dict]: ...
    @classmethod
    def _from_state(cls, arrays: dict[str, np.ndarray], meta: dict) -> Self: ...

``_from_state`` must validate what it reads (shapes, finiteness) and raise ``ValueError``.
Nested objects are stored with :func:`nest_state` / :func:`unnest_state`.
"""

from __future__ import annotations

import importlib
import json
import os
from typing import Any

import numpy as np

__all__ = ["SCHEMA_VERSION", "load", "nest_state", "save", "unnest_state"]

SCHEMA_VERSION = 1
_META_KEY = "__meta__"


def save(obj: Any, path: str | os.PathLike) -> None:
    """Save a fitted :mod:`asm` object to ``path`` (``.npz``, no pickle).

    Parameters
    ----------
    obj : object
        An estimator, DMP or skill of :mod:`asm` implementing the state protocol.
    path : str or path-like
        Destination file. ``.npz`` is appended by numpy when missing.
    """
    if not hasattr(obj, "_get_state"):
        raise ValueError(
            f"obj: {type(obj).__name__} does not support saving (no _get_state method)"
        )
    arrays, meta = obj._get_state()
    doc = {
        "schema_version": SCHEMA_VERSION,
        "module": type(obj).__module__,
        "class": type(obj).__qualname__,
        "state": meta,
    }
    payload = {k: np.asarray(v) for k, v in arrays.items()}
    for k, v in payload.items():
        if v.dtype == object:
            raise ValueError(f"obj: state array {k!r} has dtype object; expected plain numbers")
    if _META_KEY in payload:
        raise ValueError(f"obj: state array name {_META_KEY!r} is reserved")
    payload[_META_KEY] = np.array(json.dumps(doc))
    np.savez(path, **payload)


def load(path: str | os.PathLike) -> Any:
    """Load an object written by :func:`save`, validating it like user input.

    Parameters
    ----------
    path : str or path-like
        File written by :func:`save`.

    Returns
    -------
    object
        The reconstructed, fitted object.

    Raises
    ------
    ValueError
        If the file is not an asm archive, has an unknown schema version, names a class
        outside :mod:`asm`, or holds invalid state.
    """
    try:
        with np.load(path, allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except (OSError, ValueError) as exc:
        raise ValueError(
            f"path: cannot read {os.fspath(path)!r} as an .npz archive: {exc}"
        ) from exc
    if _META_KEY not in arrays:
        raise ValueError(f"path: {os.fspath(path)!r} is not an asm archive (no {_META_KEY!r})")
    try:
        doc = json.loads(str(arrays.pop(_META_KEY)))
    except json.JSONDecodeError as exc:
        raise ValueError(f"path: malformed metadata in {os.fspath(path)!r}: {exc}") from exc
    if not isinstance(doc, dict):
        raise ValueError(f"path: malformed metadata in {os.fspath(path)!r}: expected an object")
    version = doc.get("schema_version")
    if version != SCHEMA_VERSION:
        raise ValueError(
            f"path: unsupported schema_version {version!r} in {os.fspath(path)!r}; "
            f"this asm reads version {SCHEMA_VERSION}"
        )
    cls = _resolve_class(doc.get("module"), doc.get("class"))
    return cls._from_state(arrays, doc.get("state", {}))


def nest_state(prefix: str, arrays: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Prefix the array names of a nested object's state with ``prefix + '/'``."""
    return {f"{prefix}/{k}": v for k, v in arrays.items()}


def unnest_state(prefix: str, arrays: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Select and strip the arrays stored under ``prefix + '/'``."""
    head = prefix + "/"
    return {k[len(head) :]: v for k, v in arrays.items() if k.startswith(head)}


def require_array(
    arrays: dict[str, np.ndarray], name: str, *, ndim: int | None = None
) -> np.ndarray:
    """Fetch a finite numeric array from loaded state, or raise ``ValueError``."""
    if name not in arrays:
        raise ValueError(f"path: archive lacks the array {name!r}")
    a = np.asarray(arrays[name])
    if not (np.issubdtype(a.dtype, np.number) or a.dtype == bool):
        raise ValueError(f"path: array {name!r} has dtype {a.dtype}; expected numbers")
    if ndim is not None and a.ndim != ndim:
        raise ValueError(f"path: array {name!r} has {a.ndim} dimension(s); expected {ndim}")
    if np.issubdtype(a.dtype, np.floating) and not np.all(np.isfinite(a)):
        raise ValueError(f"path: array {name!r} holds NaN or inf")
    return a


def _resolve_class(module: Any, qualname: Any) -> type:
    if not isinstance(module, str) or not isinstance(qualname, str):
        raise ValueError("path: metadata lacks the object's module and class")
    if module != "asm" and not module.startswith("asm."):
        raise ValueError(f"path: refusing to load class from module {module!r} (not in asm)")
    try:
        cls = getattr(importlib.import_module(module), qualname)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"path: unknown class {module}.{qualname}") from exc
    if not hasattr(cls, "_from_state"):
        raise ValueError(f"path: class {module}.{qualname} cannot be loaded (no _from_state)")
    return cls
