"""File names and the error a damaged or foreign file raises.

:class:`FileFormatError` (a :class:`ValueError`) is what :func:`asm.persistence.load`, the
``load`` methods of :mod:`asm.data` and the readers raise for a file that is damaged or not
an asm file; :func:`damaged` builds its usual message. :func:`file_name` and
:func:`check_path` check an argument that names a file. All are re-exported by
:mod:`asm.persistence`, their public home.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

__all__ = ["FileFormatError", "check_path", "damaged", "file_name"]


class FileFormatError(ValueError):
    """A file is damaged (truncated, corrupted, tampered with) or is not an asm file.

    Raised by :func:`asm.persistence.load`, the ``load`` methods of :mod:`asm.data` and the
    CSV readers. The message names the file and, where one is at fault, the field.

    Examples
    --------
    >>> import asm
    >>> issubclass(asm.FileFormatError, ValueError)
    True
    """


def file_name(path: Any, name: str = "path") -> str:
    """Return ``os.fspath(path)`` after checking that ``path`` is a str or path-like object.

    Raises
    ------
    TypeError
        Naming ``name`` and the type given.

    Examples
    --------
    >>> import pathlib
    >>> from asm.persistence import file_name
    >>> file_name(pathlib.Path("a") / "b.npz")
    'a/b.npz'
    """
    if not isinstance(path, str | os.PathLike):
        raise TypeError(
            f"{name}: expected a file name (str or path-like), got {type(path).__name__}"
        )
    out = os.fspath(path)
    if not isinstance(out, str):
        raise TypeError(f"{name}: expected a str file name, got {type(out).__name__}")
    return out


def check_path(path: Any, name: str = "path", *, writing: bool = False) -> Path:
    """Return ``path`` as a :class:`~pathlib.Path` after checking that it can name a file.

    Its type is checked and an existing folder refused; for writing, its folder must exist.

    Parameters
    ----------
    path : str or path-like
        The file name.
    name : str, default="path"
        Argument name used in the messages.
    writing : bool, default=False
        Also refuse an existing folder and a missing parent folder (reading leaves a missing
        file to :class:`FileNotFoundError` of the read itself).

    Raises
    ------
    TypeError
        If ``path`` is not a str or path-like object.
    IsADirectoryError
        If ``path`` is an existing folder.
    FileNotFoundError
        When writing, if the folder of ``path`` does not exist.

    Examples
    --------
    >>> from asm.persistence import check_path
    >>> check_path("results/model.npz").name
    'model.npz'
    >>> check_path(3.5)
    Traceback (most recent call last):
        ...
    TypeError: path: expected a file name (str or path-like), ...
    """
    p = Path(file_name(path, name))
    if p.is_dir():
        raise IsADirectoryError(f"{name}: {os.fspath(p)!r} is a folder; expected a file")
    if writing and not p.parent.is_dir():
        raise FileNotFoundError(
            f"{name}: the folder {os.fspath(p.parent)!r} of {os.fspath(p)!r} does not exist"
        )
    return p


def damaged(path: str | os.PathLike, detail: str) -> FileFormatError:
    """Build the :class:`FileFormatError` ``'<path>' is damaged or not an asm file: <detail>``.

    A leading ``"path: "`` in ``detail`` (the convention of the ``_from_state`` messages) is
    dropped, so prefixes do not stack.
    """
    if detail.startswith("path: "):
        detail = detail[len("path: ") :]
    return FileFormatError(f"{os.fspath(path)!r} is damaged or not an asm file: {detail}")
