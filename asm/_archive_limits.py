"""The bounds loading holds an untrusted file to: archive sizes and JSON nesting.

Before anything of an archive is decompressed, :func:`check_declared_sizes` adds up the
declared sizes of its zip members and the shapes of their ``.npy`` headers against
``max_bytes`` (default :data:`MAX_ARCHIVE_BYTES`), so a small crafted archive cannot make
:func:`asm.persistence.load` allocate gigabytes. :func:`parse_json` parses an untrusted JSON
text (an archive's ``__meta__``, a CSV file's ``# asm-demonstration`` line): nesting deeper
than :data:`MAX_JSON_DEPTH`, NaN, infinity and numbers that overflow a float are refused, so
neither ``RecursionError`` nor ``OverflowError`` escapes. The public names are re-exported by
:mod:`asm.persistence`.
"""

from __future__ import annotations

import io
import json
import math
import os
import re
import zipfile
from typing import Any

import numpy as np

from asm._file_checks import FileFormatError, damaged

__all__ = [
    "MAX_ARCHIVE_BYTES",
    "MAX_JSON_DEPTH",
    "check_declared_sizes",
    "check_max_bytes",
    "json_depth",
    "parse_json",
    "too_large",
]

#: Largest total uncompressed size (bytes) of the members of an archive that
#: :func:`asm.persistence.load` reads, checked from the declared sizes before anything is
#: decompressed; pass ``max_bytes=`` to :func:`asm.persistence.load` to read a larger file.
MAX_ARCHIVE_BYTES = 512 * 1024**2

#: Deepest nesting of JSON arrays and objects that :func:`parse_json` accepts (in an
#: archive's ``__meta__`` and a CSV file's ``# asm-demonstration`` line). An asm document
#: nests at most 5 levels around a recording's free metadata, which
#: :class:`asm.data.Demonstration` limits to ``MAX_JSON_DEPTH - 8`` levels.
MAX_JSON_DEPTH = 64

# --------------------------------------------------------------------------- JSON

_JSON_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.DOTALL)


def json_depth(text: str) -> int:
    """Deepest nesting of arrays and objects in a JSON text, counted without parsing it.

    Brackets inside strings do not count. The count is linear in the text's length and uses
    no recursion, so it is safe on any input (for a malformed text it is an upper bound of
    what a parser would see).
    """
    code = np.frombuffer(_JSON_STRING.sub('""', text).encode("utf-8", "replace"), np.uint8)
    if code.size == 0:
        return 0
    step = np.zeros(code.size, np.int64)
    step[(code == ord("[")) | (code == ord("{"))] = 1
    step[(code == ord("]")) | (code == ord("}"))] = -1
    return int(max(0, np.cumsum(step).max()))


def parse_json(text: str, *, max_depth: int = MAX_JSON_DEPTH) -> Any:
    """Parse an untrusted JSON text: bounded nesting, finite numbers only.

    Parameters
    ----------
    text : str
        The JSON text (an archive's ``__meta__``, a CSV file's header line).
    max_depth : int, default=MAX_JSON_DEPTH
        Deepest admissible nesting of arrays and objects, checked before parsing
        (:func:`json_depth`), so the recursive parser never runs out of stack.

    Returns
    -------
    object
        The parsed value. Floats are finite; integers are Python ints.

    Raises
    ------
    ValueError
        If the text nests deeper than ``max_depth``, holds ``NaN``, ``Infinity`` or a number
        that overflows a float (e.g. ``1e999``), or is not JSON.

    Examples
    --------
    >>> from asm.persistence import MAX_JSON_DEPTH, parse_json
    >>> parse_json('{"a": [1, 2.5]}'), MAX_JSON_DEPTH
    ({'a': [1, 2.5]}, 64)
    >>> parse_json('{"a": NaN}')
    Traceback (most recent call last):
        ...
    ValueError: holds NaN; expected finite numbers
    """
    depth = json_depth(text)
    if depth > max_depth:
        raise ValueError(f"nested {depth} levels deep; expected at most {max_depth} levels")
    try:
        return json.loads(text, parse_constant=_no_constants, parse_float=_finite_float)
    except RecursionError as exc:  # pragma: no cover - the depth bound prevents it
        raise ValueError(f"nested too deeply (the bound is {max_depth} levels)") from exc


def _finite_float(text: str) -> float:
    v = float(text)
    if not math.isfinite(v):
        short = text if len(text) <= 24 else text[:20] + "..."
        raise ValueError(f"holds the number {short}, which overflows a float; expected finite")
    return v


def _no_constants(name: str) -> Any:
    raise ValueError(f"holds {name}; expected finite numbers")


# --------------------------------------------------------------------------- sizes


def check_max_bytes(max_bytes: Any) -> int:
    """Return ``max_bytes`` as an int after checking it is a positive integer.

    Raises
    ------
    TypeError
        If it is not an integer (a bool is not one).
    ValueError
        If it is less than 1.
    """
    if isinstance(max_bytes, bool) or not isinstance(max_bytes, int | np.integer):
        raise TypeError(f"max_bytes: expected an integer number of bytes, got {max_bytes!r}")
    if max_bytes < 1:
        raise ValueError(f"max_bytes: expected a positive number of bytes, got {max_bytes!r}")
    return int(max_bytes)


def too_large(path: str | os.PathLike, what: str, max_bytes: int) -> FileFormatError:
    """Build the :class:`FileFormatError` of a file that holds or declares ``what``."""
    return FileFormatError(
        f"{os.fspath(path)!r} is too large to load (or damaged): {what}, more than "
        f"max_bytes={max_bytes} (default MAX_ARCHIVE_BYTES); pass a larger max_bytes to load "
        f"a file you trust"
    )


def check_declared_sizes(path: str | os.PathLike, raw: bytes, max_bytes: int) -> None:
    """Refuse an archive whose members declare more than ``max_bytes`` in total.

    Reads the zip directory and the header of every member (a few hundred bytes decompressed
    each): every member must be an ``.npy`` array whose shape times item size fits in the
    member's declared size. Nothing else is decompressed.
    """
    try:
        with zipfile.ZipFile(io.BytesIO(raw)) as zf:
            total = 0
            for info in zf.infolist():
                if not info.filename.endswith(".npy"):
                    raise damaged(
                        path, f"member {info.filename!r} is not an array (.npy) of an asm archive"
                    )
                total += info.file_size
                if total > max_bytes:
                    raise too_large(path, f"its members declare at least {total} bytes", max_bytes)
                with zf.open(info) as fh:
                    n = _npy_data_bytes(fh)
                if n > info.file_size:
                    raise damaged(
                        path,
                        f"member {info.filename!r} declares an array of {n} bytes in "
                        f"{info.file_size} bytes",
                    )
    except FileFormatError:
        raise
    except Exception as exc:  # a zip directory or npy header that cannot be read
        raise damaged(path, "its zip structure or array headers cannot be decoded") from exc


def _npy_data_bytes(fh: Any) -> int:
    """Bytes of array data an ``.npy`` header declares (shape times item size)."""
    version = np.lib.format.read_magic(fh)
    if version == (1, 0):
        shape, _, dtype = np.lib.format.read_array_header_1_0(fh)
    elif version == (2, 0):
        shape, _, dtype = np.lib.format.read_array_header_2_0(fh)
    else:
        raise ValueError(f"unsupported .npy format version {version}")
    return math.prod(int(d) for d in shape) * int(dtype.itemsize)
