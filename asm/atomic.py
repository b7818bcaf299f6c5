r"""Files written whole: a temporary file in the target's folder, then :func:`os.replace`.

A full disk, an exception or a killed process while writing leaves the target as it was (the
good file already there, or no file), never a truncated one. The temporary file is named
``.<name>.<random>.tmp`` beside the target, so the rename stays on one file system and is
atomic on POSIX and Windows; it is removed when the write fails.

Examples
--------
>>> import tempfile, pathlib
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> with atomic_write(folder / "table.csv") as fh:
...     _ = fh.write("depth_m,rmse_N\n0.13,0.46\n")
>>> (folder / "table.csv").read_text().splitlines()[1]
'0.13,0.46'
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

__all__ = ["atomic_write", "save_figure", "write_bytes", "write_text"]


@contextlib.contextmanager
def atomic_write(
    path: str | os.PathLike[str],
    mode: str = "w",
    *,
    encoding: str | None = "utf-8",
    newline: str | None = None,
) -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path``; on a clean exit, replace ``path`` with it.

    Parameters
    ----------
    path : str or path-like
        The target file. Its folder must exist.
    mode : {"w", "wb"}, default="w"
        Text or binary.
    encoding : str or None, default="utf-8"
        Text encoding (ignored for ``"wb"``).
    newline : str or None, optional
        As :func:`open` (``""`` for the :mod:`csv` module).

    Yields
    ------
    file object
        The open temporary file. Its contents are flushed and synced to disk, then moved to
        ``path`` in one rename. If the block raises (``OSError`` of a full disk,
        ``KeyboardInterrupt``, ...), the temporary file is removed, ``path`` is left as it
        was, and the exception propagates.

    Raises
    ------
    ValueError
        If ``mode`` is neither ``"w"`` nor ``"wb"``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from asm.atomic import atomic_write
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = pathlib.Path(tmp.name) / "notes.txt"
    >>> with atomic_write(path) as f:
    ...     _ = f.write("written whole")
    >>> path.read_text()
    'written whole'
    >>> tmp.cleanup()
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"mode: expected 'w' or 'wb', got {mode!r}")
    target = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        if mode == "wb":
            fh: IO[Any] = os.fdopen(fd, "wb")
        else:
            fh = os.fdopen(fd, "w", encoding=encoding, newline=newline)
        with fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        _keep_mode(target, tmp)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _keep_mode(target: Path, tmp: str) -> None:
    """Give the new file the permissions an ordinary ``open(path, "w")`` would have."""
    try:
        mode = target.stat().st_mode & 0o777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    os.chmod(tmp, mode)


def write_text(path: str | os.PathLike[str], text: str, *, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` whole (see :func:`atomic_write`); return the path.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from asm.atomic import write_text
    >>> tmp = tempfile.TemporaryDirectory()
    >>> write_text(pathlib.Path(tmp.name) / "t.txt", "hello").read_text()
    'hello'
    >>> tmp.cleanup()
    """
    with atomic_write(path, "w", encoding=encoding) as fh:
        fh.write(text)
    return Path(path)


def write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` whole (see :func:`atomic_write`); return the path.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from asm.atomic import write_bytes
    >>> tmp = tempfile.TemporaryDirectory()
    >>> write_bytes(pathlib.Path(tmp.name) / "b.bin", b"ab").stat().st_size
    2
    >>> tmp.cleanup()
    """
    with atomic_write(path, "wb") as fh:
        fh.write(data)
    return Path(path)


def save_figure(fig: Any, path: str | os.PathLike[str], **savefig: Any) -> Path:
    """Save a matplotlib figure to ``path`` whole (see :func:`atomic_write`); return the path.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (left open).
    path : str or path-like
        The image file; its suffix gives the format (``.png``, ``.pdf``, ``.svg``, ...).
    **savefig
        Passed to ``fig.savefig`` (e.g. ``dpi``).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> from asm.atomic import save_figure
    >>> fig, ax = plt.subplots()
    >>> tmp = tempfile.TemporaryDirectory()
    >>> save_figure(fig, pathlib.Path(tmp.name) / "f.png").name
    'f.png'
    >>> tmp.cleanup()
    """
    fmt = Path(path).suffix.lstrip(".") or None
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format=fmt, **savefig)
    return Path(path)
