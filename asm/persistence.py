"""Saving and loading fitted models, skills, DMPs and recordings as plain data (no pickle).

The file is a single ``.npz`` archive written with ``allow_pickle=False``: the numeric state as
named arrays and, under the key ``__meta__``, a JSON document with the schema version, the
object's class and its JSON-serialisable state (hyper-parameters, names, units). The archive's
comment (the last bytes of the file) carries a CRC-32 of everything before it, so any change to
the file after it was written (a truncation, a flipped bit) is detected on loading.

Loading treats the file as untrusted input. Whatever is wrong with it — missing bytes, random
bytes, a corrupted zip structure, a checksum mismatch, an unknown schema version, a class
outside :mod:`asm`, a missing, non-numeric or non-finite array, a value of the wrong type —
raises one exception, :class:`FileFormatError` (a :class:`ValueError`), whose message names
the file, says it is damaged or not an asm file, and names the offending field. A missing file
raises :class:`FileNotFoundError`. Archives written by earlier versions (without the checksum
comment) still load; their content is checked by the zip CRCs and the validation below.

Loading also bounds what the file can make it do. Before anything is decompressed, the
declared sizes of the zip members and the shapes of the ``.npy`` headers are added up and
checked against ``max_bytes`` (default :data:`MAX_ARCHIVE_BYTES`, 512 MiB; the file itself
must not be larger either), so a small crafted archive cannot make :func:`load` allocate
gigabytes; numpy's ``MemoryError`` never escapes. The JSON document is parsed by
:func:`parse_json`: nesting deeper than :data:`MAX_JSON_DEPTH` (64 levels), NaN, infinity and
numbers that overflow a float (``1e999``) are refused before or while parsing, so neither
``RecursionError`` nor ``OverflowError`` escapes. Every refusal is a :class:`FileFormatError`
naming the file and the problem.

Saving writes only what loading accepts: :func:`save` refuses a state whose metadata holds NaN
or infinity (naming the field) and loads the archive back from memory before writing it, so a
hyper-parameter changed after ``fit`` to a value the loader refuses (e.g. ``tol=inf``) is
refused on saving, with the loader's message. The file is written whole
(:func:`asm.atomic.atomic_write`): a failure while writing leaves a good file already at the
target intact and no temporary file behind.

Loaded states are held to the bounds of fitted ones (:func:`require_bounded`, default bound
:data:`asm._checks.MAGNITUDE_MAX`, 1e150, the bound on the data the sensory models fit):
each class's ``_from_state`` bounds its arrays as ``fit`` bounds its input, recomputes what
``fit`` derives (kernel radii, distance scales) and checks that the rebuilt model predicts
finite values, so a file edited to hold, e.g., a mixture mean of 1e300 or a DMP goal of 1e307
is refused on loading rather than predicting NaN later. Counts in the metadata are integers
up to :data:`MAX_COUNT` (:func:`require_int`).

Any :mod:`asm` class can take part by implementing the state protocol::

    def _get_state(self) -> tuple[dict[str, np.ndarray], dict]: ...
    @classmethod
    def _from_state(cls, arrays: dict[str, np.ndarray], meta: dict) -> Self: ...

Before ``_from_state`` is called, every array has been checked to hold plain numbers (bool,
integer or float) and every float array to be finite; the metadata holds no NaN or infinity.
``_from_state`` must validate the rest (shapes, ranges, types of metadata) and raise
``ValueError`` (or ``TypeError``, ``KeyError``, ``IndexError``, ``OverflowError``,
``AttributeError``), which :func:`load` turns into a :class:`FileFormatError`. Nested
objects are stored with :func:`nest_state` / :func:`unnest_state`.

This module holds saving, loading and the container (the checksum trailer, the document, the
class lookup). The rest is imported from private modules and re-exported here, its public
home: :class:`FileFormatError`, :func:`file_name` and :func:`check_path` from
:mod:`asm._file_checks`; the bounds (:data:`MAX_ARCHIVE_BYTES`, :data:`MAX_JSON_DEPTH`,
:func:`parse_json`) from :mod:`asm._archive_limits`; the checks of loaded state
(:func:`require_array`, :func:`require_bounded`, :func:`require_int`, :data:`MAX_COUNT`, ...)
from :mod:`asm._loaded_state`.
"""

from __future__ import annotations

import importlib
import io
import json
import math
import os
import re
import struct
import zlib
from typing import Any

import numpy as np

from asm._archive_limits import (
    MAX_ARCHIVE_BYTES,
    MAX_JSON_DEPTH,
    check_declared_sizes,
    check_max_bytes,
    json_depth,
    parse_json,
    too_large,
)
from asm._file_checks import FileFormatError, check_path, damaged, file_name
from asm._loaded_state import (
    MAX_COUNT,
    estimator_from_meta,
    json_params,
    nest_state,
    require_array,
    require_bounded,
    require_int,
    require_nondecreasing,
    unnest_state,
)
from asm.atomic import atomic_write

__all__ = [
    "MAX_ARCHIVE_BYTES",
    "MAX_COUNT",
    "MAX_JSON_DEPTH",
    "SCHEMA_VERSION",
    "FileFormatError",
    "check_path",
    "estimator_from_meta",
    "file_name",
    "json_params",
    "load",
    "nest_state",
    "parse_json",
    "require_array",
    "require_bounded",
    "require_int",
    "require_nondecreasing",
    "resolve_class",
    "save",
    "unnest_state",
]

SCHEMA_VERSION = 1
_META_KEY = "__meta__"
_ZIP_LOCAL = b"PK\x03\x04"
_ZIP_END = b"PK\x05\x06"  # end-of-central-directory record: 22 bytes, then the comment
_END_SIZE = 22
_TAG = b"asm-crc32:"
_TRAILER = re.compile(rb"asm-crc32:([0-9a-f]{8})")
_TRAILER_SIZE = len(_TAG) + 8


def save(obj: Any, path: str | os.PathLike, *, max_bytes: int = MAX_ARCHIVE_BYTES) -> None:
    """Save a fitted :mod:`asm` object to ``path`` (``.npz``, no pickle, CRC-32 trailer).

    The archive is built in memory, loaded back from memory with the checks of :func:`load`,
    and only then written, whole (:func:`asm.atomic.atomic_write`): a failure while writing
    (a full disk, an interrupt) leaves a file already at ``path`` as it was and no
    temporary file.

    Parameters
    ----------
    obj : object
        An estimator, DMP, skill or recording of :mod:`asm` implementing the state protocol.
    path : str or path-like
        Destination file. ``.npz`` is appended when missing (as :func:`numpy.savez` does).
    max_bytes : int, default=MAX_ARCHIVE_BYTES
        The archive must load with ``load(path, max_bytes=max_bytes)``: its arrays and
        metadata may hold at most this many bytes.

    Raises
    ------
    ValueError
        If ``obj`` cannot be saved: no state protocol, a class outside :mod:`asm`, metadata
        holding NaN or infinity or nested deeper than :data:`MAX_JSON_DEPTH` (the field is
        named), a state larger than ``max_bytes``, or a state that :func:`load` would refuse
        (e.g. a hyper-parameter set to an invalid value after ``fit``; the loader's message
        follows). Nothing is written then.
    TypeError
        If ``path`` is not a str or path-like object.
    OSError
        If the file cannot be written (``IsADirectoryError`` for a folder,
        ``FileNotFoundError`` for a missing folder, a full disk); a file already at ``path``
        is left intact.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import asm
    >>> from asm.persistence import MAX_ARCHIVE_BYTES, SCHEMA_VERSION
    >>> from asm.synthetic import make_insertion_like_library
    >>> X, y, _ = make_insertion_like_library(n_samples=30, random_state=0)
    >>> model = asm.NearestDemoRegressor().fit(X, y)
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = pathlib.Path(tmp.name) / "model.npz"
    >>> asm.save(model, path)
    >>> again = asm.load(path)
    >>> print(type(again).__name__, bool((again.predict(X) == model.predict(X)).all()))
    NearestDemoRegressor True
    >>> print(SCHEMA_VERSION, MAX_ARCHIVE_BYTES)
    1 536870912
    >>> tmp.cleanup()
    """
    max_bytes = check_max_bytes(max_bytes)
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
    _require_finite_json(meta, "state")
    text = json.dumps(doc, allow_nan=False)
    depth = json_depth(text)
    if depth > MAX_JSON_DEPTH:
        raise ValueError(
            f"obj: its metadata nests {depth} levels deep; archives hold at most "
            f"MAX_JSON_DEPTH={MAX_JSON_DEPTH}"
        )
    payload[_META_KEY] = np.array(text)
    buf = io.BytesIO()
    np.savez(buf, **payload)
    data = _with_trailer(buf.getvalue())
    target = file_name(path)
    if not target.endswith(".npz"):
        target += ".npz"
    check_path(target, writing=True)
    _check_loads_back(obj, target, data, max_bytes)
    with atomic_write(target, "wb") as fh:
        fh.write(data)


def _check_loads_back(obj: Any, target: str, data: bytes, max_bytes: int) -> None:
    """Load the archive ``data`` from memory as :func:`load` would; raise if it refuses."""
    try:
        arrays, doc = _decode(target, data, max_bytes)
        cls = resolve_class(doc.get("module"), doc.get("class"))
        cls._from_state(arrays, doc["state"])
    except (ValueError, TypeError, KeyError, IndexError, OverflowError, AttributeError) as exc:
        detail = str(exc)
        head = f"{target!r} is damaged or not an asm file: "
        detail = detail[len(head) :] if detail.startswith(head) else detail
        if detail.startswith("path: "):
            detail = detail[len("path: ") :]
        raise ValueError(
            f"obj: this {type(obj).__name__} would not load back, so it is not saved: {detail}"
        ) from exc


def load(path: str | os.PathLike, *, max_bytes: int = MAX_ARCHIVE_BYTES) -> Any:
    """Load an object written by :func:`save`, validating it like user input.

    Parameters
    ----------
    path : str or path-like
        File written by :func:`save`.
    max_bytes : int, default=MAX_ARCHIVE_BYTES
        Largest file, and largest total of the declared (uncompressed) sizes of its members,
        in bytes, that is read; checked before anything is decompressed.

    Returns
    -------
    object
        The reconstructed, fitted object.

    Raises
    ------
    TypeError
        If ``path`` is not a str or path-like object (``max_bytes`` not an integer).
    FileNotFoundError
        If there is no such file (``IsADirectoryError`` for a folder).
    FileFormatError
        If the file is damaged (truncated, corrupted, checksum mismatch) or not an asm
        archive (no metadata, unknown schema version, class outside :mod:`asm`), declares
        more than ``max_bytes``, nests its metadata deeper than :data:`MAX_JSON_DEPTH`, or
        holds invalid state. The message names the file and the offending field.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import asm
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = pathlib.Path(tmp.name) / "not_asm.npz"
    >>> _ = path.write_bytes(b"just some bytes")
    >>> asm.load(path)
    Traceback (most recent call last):
        ...
    asm._file_checks.FileFormatError: '...not_asm.npz' is damaged or not ...
    >>> tmp.cleanup()
    """
    arrays, doc = read_archive(path, max_bytes=max_bytes)
    try:
        cls = resolve_class(doc.get("module"), doc.get("class"))
        return cls._from_state(arrays, doc["state"])
    except FileFormatError:
        raise
    except (ValueError, TypeError, KeyError, IndexError, OverflowError, AttributeError) as exc:
        # (AttributeError: metadata of the wrong JSON type reaching a ``_from_state``)
        raise damaged(path, str(exc)) from exc
    except MemoryError as exc:
        raise damaged(path, "its state does not fit in memory") from exc


def read_archive(
    path: str | os.PathLike, *, max_bytes: int = MAX_ARCHIVE_BYTES
) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Read and check an asm archive: its arrays and its JSON document.

    The arrays hold plain numbers (float arrays are finite); the document is an object with an
    integer ``schema_version`` equal to :data:`SCHEMA_VERSION`, string ``module`` and
    ``class`` and an object ``state``.

    Parameters
    ----------
    path : str or path-like
        The archive.
    max_bytes : int, default=MAX_ARCHIVE_BYTES
        Bound on the file's size and on the declared sizes of its members (see :func:`load`).

    Raises
    ------
    FileNotFoundError
        If there is no such file.
    FileFormatError
        If the file is damaged, not an asm archive or too large.
    """
    max_bytes = check_max_bytes(max_bytes)
    p = check_path(path)
    size = p.stat().st_size
    if size > max_bytes:
        raise too_large(path, f"the file has {size} bytes", max_bytes)
    return _decode(path, p.read_bytes(), max_bytes)


def _decode(
    path: str | os.PathLike, raw: bytes, max_bytes: int
) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Check and decode the bytes of an archive (see :func:`read_archive`)."""
    _check_container(path, raw)
    check_declared_sizes(path, raw, max_bytes)
    try:
        with np.load(io.BytesIO(raw), allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except MemoryError as exc:
        raise FileFormatError(
            f"{os.fspath(path)!r} is too large to load: its arrays do not fit in the memory "
            f"available"
        ) from exc
    except Exception as exc:  # any failure to decode the bytes means they are not intact
        raise damaged(path, "its zip structure or array data cannot be decoded") from exc
    if _META_KEY not in arrays:
        raise damaged(path, f"not an asm archive (no {_META_KEY!r} field)")
    meta = arrays.pop(_META_KEY)
    if meta.dtype.kind != "U" or meta.ndim != 0:
        raise damaged(path, f"field {_META_KEY!r} is not a JSON string")
    try:
        doc = parse_json(str(meta))
    except ValueError as exc:
        raise damaged(path, f"field {_META_KEY!r} is malformed JSON: {exc}") from exc
    _check_document(path, doc)
    for name, a in arrays.items():
        if a.dtype.kind not in "biuf":
            raise damaged(path, f"field {name!r} has dtype {a.dtype}; expected numbers")
        if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
            raise damaged(path, f"field {name!r} holds NaN or inf")
    return arrays, doc


def _require_finite_json(value: Any, where: str) -> None:
    """Raise a ``ValueError`` naming the first NaN or infinity in plain data ``value``."""
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(
            f"obj: state field {where!r} is {value!r}; an archive holds finite numbers only "
            f"(set a finite value before saving)"
        )
    if isinstance(value, dict):
        for k, v in value.items():
            _require_finite_json(v, f"{where}/{k}")
    elif isinstance(value, list | tuple):
        for i, v in enumerate(value):
            _require_finite_json(v, f"{where}[{i}]")


# --------------------------------------------------------------------------- the container


def _with_trailer(data: bytes) -> bytes:
    """Set the zip comment to ``asm-crc32:<crc of every byte before the 8 hex digits>``."""
    if data[-_END_SIZE : -_END_SIZE + 4] != _ZIP_END or data[-2:] != b"\x00\x00":
        raise RuntimeError("numpy.savez wrote an archive with a comment; cannot add a checksum")
    head = data[:-2] + struct.pack("<H", _TRAILER_SIZE) + _TAG
    return head + f"{zlib.crc32(head):08x}".encode("ascii")


def _check_container(path: str | os.PathLike, raw: bytes) -> None:
    """Refuse empty, non-zip, truncated or checksum-failing bytes before parsing them."""
    if not raw:
        raise damaged(path, "the file is empty")
    if not raw.startswith(_ZIP_LOCAL):
        raise damaged(path, "not an .npz (zip) archive")
    end = raw.rfind(_ZIP_END, max(0, len(raw) - _END_SIZE - 0xFFFF))
    if end < 0 or len(raw) < end + _END_SIZE:
        raise damaged(path, "truncated (no end-of-archive record)")
    (declared,) = struct.unpack("<H", raw[end + 20 : end + 22])
    comment = raw[end + _END_SIZE :]
    if len(comment) != declared:
        raise damaged(
            path, f"truncated (archive comment of {len(comment)} bytes, declared {declared})"
        )
    if not comment:
        return  # an archive written before the checksum trailer: the zip CRCs still apply
    m = _TRAILER.fullmatch(comment)
    if m is None:
        raise damaged(path, "unknown archive comment (expected the asm checksum)")
    if zlib.crc32(raw[:-8]) != int(m.group(1), 16):
        raise damaged(path, "checksum mismatch (the file was modified or corrupted)")


def _check_document(path: str | os.PathLike, doc: Any) -> None:
    if not isinstance(doc, dict):
        raise damaged(path, f"field {_META_KEY!r} must be a JSON object")
    version = doc.get("schema_version")
    if isinstance(version, bool) or not isinstance(version, int):
        raise damaged(path, f"field 'schema_version' must be an integer, got {version!r}")
    if version != SCHEMA_VERSION:
        raise damaged(
            path,
            f"unsupported schema_version {version!r}; this asm reads version {SCHEMA_VERSION}",
        )
    if not isinstance(doc.get("state", {}), dict):
        raise damaged(path, "field 'state' must be a JSON object")
    doc.setdefault("state", {})


def resolve_class(module: Any, qualname: Any) -> type:
    """Return the :mod:`asm` class a saved document names, or raise ``ValueError``.

    Only classes of :mod:`asm` with a ``_from_state`` are resolved (a nested object's state,
    e.g. the template DMP of a :class:`~asm.generalization.MovementGeneralizer`, names its
    class the same way).

    Examples
    --------
    >>> from asm.persistence import resolve_class
    >>> resolve_class("asm.lwr_rbf", "LWRRBFRegressor").__name__
    'LWRRBFRegressor'
    >>> resolve_class("os", "system")
    Traceback (most recent call last):
        ...
    ValueError: path: refusing to load class from module 'os' ...
    """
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


#: The former private name, still imported by :mod:`asm.skill`.
_resolve_class = resolve_class
