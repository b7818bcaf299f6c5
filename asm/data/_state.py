"""Recordings and libraries in :mod:`asm.persistence` archives (``.npz``, JSON metadata).

A recording's state: the arrays ``t``, ``motion`` and, when present, ``wrench``,
``velocities``, ``accelerations``; the metadata ``data_schema_version`` (an integer),
``kind``, ``params``, ``param_units``, ``channel_names`` and ``metadata``. A library nests the
state of recording ``i`` under ``demo<i>/`` and lists their metadata under ``demos``.
Loading validates everything like user input and raises
:class:`~asm.persistence.FileFormatError` naming the file and the field.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Self

from numpy.typing import NDArray

from asm import persistence
from asm.data._validation import DATA_SCHEMA_VERSION

if TYPE_CHECKING:
    from asm.data._library import DemonstrationLibrary
    from asm.data._recording import Demonstration

_RECORDING_META = ("kind", "params", "param_units", "channel_names", "metadata")
_RECORDING_ARRAYS = ("t", "motion", "wrench", "velocities", "accelerations")


def save(
    obj: Any, path: str | os.PathLike, *, max_bytes: int = persistence.MAX_ARCHIVE_BYTES
) -> Path:
    """Save ``obj`` with :func:`asm.persistence.save`; returns the file (``.npz`` appended)."""
    p = Path(persistence.file_name(path))
    if p.suffix != ".npz":
        p = p.with_name(p.name + ".npz")
    persistence.save(obj, p, max_bytes=max_bytes)
    return p


def load(
    cls: type, path: str | os.PathLike, *, max_bytes: int = persistence.MAX_ARCHIVE_BYTES
) -> Any:
    """Load an archive that must hold a ``cls``, else :class:`~asm.persistence.FileFormatError`."""
    obj = persistence.load(path, max_bytes=max_bytes)
    if not isinstance(obj, cls):
        raise persistence.FileFormatError(
            f"{os.fspath(path)!r} is not an asm {cls.__name__} file: it holds a "
            f"{type(obj).__name__}"
        )
    return obj


class Persistent:
    """``save`` and ``load`` of :class:`Demonstration` and :class:`DemonstrationLibrary`.

    A subclass provides ``_get_state`` and ``_from_state`` (:mod:`asm.persistence`).
    """

    def save(
        self, path: str | os.PathLike, *, max_bytes: int = persistence.MAX_ARCHIVE_BYTES
    ) -> Path:
        """Save to one ``.npz`` file (``allow_pickle=False``, JSON metadata), written whole.

        Parameters
        ----------
        path : str or path-like
            Destination; ``.npz`` is appended when missing. A failure while writing leaves a
            file already there intact (:func:`asm.atomic.atomic_write`).
        max_bytes : int, default=MAX_ARCHIVE_BYTES
            The file must load with ``load(path, max_bytes=max_bytes)`` (512 MiB).

        Returns
        -------
        Path
            The file written.

        Raises
        ------
        ValueError
            If the archive would be larger than ``max_bytes`` or would not load back.
        """
        return save(self, path, max_bytes=max_bytes)

    @classmethod
    def load(
        cls, path: str | os.PathLike, *, max_bytes: int = persistence.MAX_ARCHIVE_BYTES
    ) -> Self:
        """Load a file written by :meth:`save`, validating it like user input.

        Parameters
        ----------
        path : str or path-like
            The ``.npz`` file.
        max_bytes : int, default=MAX_ARCHIVE_BYTES
            Largest file (and total declared size of its members) read, in bytes, checked
            before anything is decompressed (see :func:`asm.persistence.load`).

        Raises
        ------
        FileNotFoundError
            If there is no such file.
        asm.persistence.FileFormatError
            A :class:`ValueError`: if the file is damaged (truncated, corrupted, tampered
            with), not an asm archive, of an unknown schema version, holds another object (a
            library where a recording is loaded, or the reverse), larger than ``max_bytes``
            or invalid data. The message names the file and the offending field.
        """
        return load(cls, path, max_bytes=max_bytes)


def recording_state(demo: Demonstration) -> tuple[dict[str, NDArray], dict[str, Any]]:
    """Return the arrays and metadata of one recording (see the module)."""
    arrays: dict[str, NDArray] = {"t": demo.t, "motion": demo.motion}
    if demo.wrench is not None:
        arrays["wrench"] = demo.wrench
    if demo.has_velocities:
        arrays["velocities"] = demo.velocities
    if demo.has_accelerations:
        arrays["accelerations"] = demo.accelerations
    meta = {
        "data_schema_version": DATA_SCHEMA_VERSION,
        "kind": demo.kind,
        "params": demo.params,
        "param_units": demo.param_units,
        "channel_names": list(demo.channel_names),
        "metadata": demo.metadata,
    }
    return arrays, meta


def recording_from_state(
    cls: type[Demonstration],
    arrays: dict[str, NDArray],
    meta: dict[str, Any],
    *,
    where: str = "",
) -> Demonstration:
    """Rebuild a recording, validated like user input; ``where`` prefixes the field names."""
    _check_version(meta, f"recording {where[:-1]}" if where else "recording")
    for key in _RECORDING_META:
        if key not in meta:
            raise ValueError(f"field {where + key!r}: missing from the recording metadata")
    extra = set(arrays) - set(_RECORDING_ARRAYS)
    if extra:
        raise ValueError(f"unexpected array(s) {sorted(where + k for k in extra)} in a recording")
    got = {}
    for k in _RECORDING_ARRAYS:
        if k in arrays or k in ("t", "motion"):
            try:
                got[k] = persistence.require_array(arrays, k, ndim=1 if k == "t" else 2)
            except ValueError as exc:
                raise ValueError(str(exc).replace(repr(k), repr(where + k))) from exc
        else:
            got[k] = None
    names = meta["channel_names"]
    if not isinstance(names, list):
        raise ValueError(f"field {where + 'channel_names'!r} must be a list")
    motion = got["motion"]
    try:
        return cls(
            got["t"],
            None if motion.shape[1] == 0 and meta["kind"] == "joint" else motion,
            got["wrench"],
            kind=meta["kind"],
            params=meta["params"],
            param_units=meta["param_units"],
            velocities=got["velocities"],
            accelerations=got["accelerations"],
            channel_names=names if got["wrench"] is not None else None,
            metadata=meta["metadata"],
        )
    except ValueError as exc:
        raise ValueError(f"invalid recording: field {where}{exc}") from exc


def library_state(lib: DemonstrationLibrary) -> tuple[dict[str, NDArray], dict[str, Any]]:
    """Return the arrays and metadata of a library (see the module)."""
    arrays: dict[str, NDArray] = {}
    metas = []
    for i, d in enumerate(lib):
        a, m = recording_state(d)
        arrays.update(persistence.nest_state(f"demo{i}", a))
        metas.append(m)
    meta = {
        "data_schema_version": DATA_SCHEMA_VERSION,
        "param_names": list(lib.param_names),
        "demos": metas,
    }
    return arrays, meta


def library_from_state(
    cls: type[DemonstrationLibrary],
    demo_cls: type[Demonstration],
    arrays: dict[str, NDArray],
    meta: dict[str, Any],
) -> DemonstrationLibrary:
    """Rebuild a library, validated like user input."""
    _check_version(meta, "library")
    metas = meta.get("demos")
    names = meta.get("param_names")
    if not isinstance(metas, list) or not isinstance(names, list):
        raise ValueError("fields 'demos' and 'param_names' must be lists in a library")
    prefixes = {k.split("/", 1)[0] for k in arrays}
    expected = {f"demo{i}" for i in range(len(metas))}
    if prefixes != expected:
        raise ValueError(
            f"the archive's arrays {sorted(prefixes)} do not match its {len(metas)} recording(s)"
        )
    demos = [
        recording_from_state(
            demo_cls, persistence.unnest_state(f"demo{i}", arrays), m, where=f"demo{i}/"
        )
        for i, m in enumerate(metas)
    ]
    try:
        return cls(demos, names)
    except ValueError as exc:
        raise ValueError(f"invalid library: {exc}") from exc


def _check_version(meta: Any, what: str) -> None:
    if not isinstance(meta, dict):
        raise ValueError(f"malformed {what} metadata (expected an object)")
    version = meta.get("data_schema_version")
    if isinstance(version, bool) or not isinstance(version, int):
        raise ValueError(
            f"field 'data_schema_version' of a {what} must be an integer, got {version!r}"
        )
    if version != DATA_SCHEMA_VERSION:
        raise ValueError(
            f"unsupported data_schema_version {version!r} for a {what}; this asm "
            f"reads version {DATA_SCHEMA_VERSION}"
        )
