"""The files of one recording: CSV (read and write) and MATLAB ``.mat`` (read).

The readers and the writer behind :meth:`Demonstration.from_csv`, :meth:`Demonstration.to_csv`
and :meth:`Demonstration.from_mat`, with their documentation (the formats, the parameters,
the errors); the work is done by :mod:`asm.data._csv` and :mod:`asm.data._matlab`.

CSV columns
-----------
Accepted column names (case-insensitive, any order; a file written by another tool
is renamed to them with ``columns=``):

- time: ``t`` or ``time`` (seconds), or the column named by ``time=``; a file
  without one needs ``rate=``;
- joint motion: ``q0 .. q{n-1}`` (or ``q1 .. qn``) in rad; joint velocities
  ``dq<i>`` (rad/s) and accelerations ``ddq<i>`` (rad/s^2), optional;
- Cartesian motion: ``x, y, z`` (m) and ``qw, qx, qy, qz`` (unit quaternion);
  velocities ``dx, dy, dz, wx, wy, wz`` (m/s, rad/s) and accelerations
  ``ddx, ddy, ddz, dwx, dwy, dwz``, optional;
- wrench: ``Fx, Fy, Fz, Mx, My, Mz`` (``Tx, Ty, Tz`` also accepted for moments; the
  names are kept as written, in file order), N and N·m; further sensor columns may be
  named in ``channels``.

``#`` starts a comment (whole line or trailing); a first line ``# asm-demonstration {json}``
(written by :meth:`Demonstration.to_csv`) supplies kind, task parameters, units and metadata.
The arguments of :func:`demonstration_from_csv` take precedence over it. Any other column
raises unless listed in ``ignore``: nothing is dropped silently.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from asm.data._csv import read_demonstration, write_csv
from asm.data._matlab import read_mat
from asm.persistence import MAX_ARCHIVE_BYTES

if TYPE_CHECKING:
    from asm.data._recording import Demonstration

__all__ = ["demonstration_from_csv", "demonstration_from_mat", "demonstration_to_csv"]


def demonstration_to_csv(
    demo: Demonstration, path: str | os.PathLike, *, max_bytes: int = MAX_ARCHIVE_BYTES
) -> Path:
    """Write the recording as CSV (exact: 17 significant digits), whole.

    The first line is a comment ``# asm-demonstration {json}`` carrying the schema version,
    kind, task parameters, units, metadata, the number of rows ``n_rows`` and the CRC-32
    of the rows ``crc32`` (so :meth:`Demonstration.from_csv` detects a truncated file);
    then a header row (see :meth:`Demonstration.from_csv`), then one row per sample. The
    file is written to a temporary file beside ``path`` and renamed: a failure leaves a
    file already at ``path`` intact.

    Parameters
    ----------
    demo : Demonstration
        The recording.
    path : str or path-like
        The file; its folder must exist.
    max_bytes : int, default=MAX_ARCHIVE_BYTES
        The file must be readable by ``from_csv(path, max_bytes=max_bytes)``: a larger
        one is refused before anything is written.

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        If a channel name cannot be a CSV column (a comma, quote, ``#``, a line break,
        surrounding spaces, a case duplicate or a time or motion column's name), or the
        file would be larger than ``max_bytes``.
    """
    return write_csv(demo, path, max_bytes=max_bytes)


def demonstration_from_mat(
    cls: type[Demonstration],
    path: str | os.PathLike,
    *,
    t: str | None = None,
    rate: float | None = None,
    wrench: str | Sequence[str] | None = None,
    pose: str | Sequence[str] | None = None,
    joints: str | Sequence[str] | None = None,
    params: Mapping[str, float] | Sequence[str] | None = None,
    param_units: Mapping[str, str] | None = None,
    quaternion: str = "wxyz",
    units: Mapping[str, str] | None = None,
    channel_names: Sequence[str] | None = None,
    metadata: Mapping[str, Any] | None = None,
    max_bytes: int = MAX_ARCHIVE_BYTES,
) -> Demonstration:
    """Read one recording from a MATLAB ``.mat`` file through a mapping of variable names.

    Versions 4 to 7 are read with :func:`scipy.io.loadmat`; v7.3 (HDF5) needs the
    ``hdf5`` extra (h5py). See :mod:`asm.data._matlab` for the layouts and the bounds;
    several trials in one file: :meth:`DemonstrationLibrary.from_mat`.

    Parameters
    ----------
    path : str or path-like
        The ``.mat`` file.
    t : str, optional
        Variable of the time stamps, ``(T,)``, ``(T, 1)`` or ``(1, T)`` (s, or
        ``units["time"]``), strictly increasing. Exactly one of ``t`` and ``rate``.
    rate : float, optional
        Sample rate (Hz) of a file without time stamps: ``t = k / rate``.
    wrench : str or list of str, optional
        Variable(s) of the wrench, ``(T, 6)`` ``[Fx, Fy, Fz, Mx, My, Mz]`` (N, N·m) or
        ``(T, 3)`` forces; a list is joined column-wise (``["F", "M"]``).
    pose : str or list of str, optional
        Variable(s) of the pose ``(T, 7)`` ``[x, y, z, qw, qx, qy, qz]`` (m).
    joints : str or list of str, optional
        Variable(s) of the joint angles ``(T, n)`` (rad). Names may be dotted paths into
        a struct (``"run.ft"``); at least one of ``wrench``, ``pose``, ``joints``, at
        most one of ``pose`` and ``joints``.
    params : dict or list of str, optional
        Task parameters: the values (``{"depth": 0.13}``), or names of scalar variables
        of the file (``["depth"]``) to read them from.
    param_units, metadata
        As in :class:`~asm.data.Demonstration`; the metadata also records ``source="mat"`` (and
        ``sample_rate_hz`` with ``rate``).
    quaternion : {"wxyz", "xyzw", "rpy"}, default="wxyz"
        Order of the quaternion in the pose; ``"rpy"``: the pose is ``[x, y, z, roll,
        pitch, yaw]`` (rad, or ``units["angle"]``; extrinsic x-y-z as in ROS, ``R =
        Rz(yaw) Ry(pitch) Rx(roll)``), converted to the unit quaternion.
    units : dict of str to str, optional
        Units the file holds, by quantity (``time``, ``length``, ``angle``, ``force``,
        ``torque``), converted to SI; never guessed.
    channel_names : sequence of str, optional
        Names of the wrench columns; required unless it has 6 or 3.
    max_bytes : int, default=MAX_ARCHIVE_BYTES
        Largest file and largest declared size of the variables read (bytes).

    Returns
    -------
    Demonstration

    Raises
    ------
    ImportError
        For a v7.3 file without h5py (naming the ``hdf5`` extra).
    FileNotFoundError
        If there is no such file.
    asm.persistence.FileFormatError
        Naming the file, the variable (or field) and what was expected: not a
        ``.mat`` file, a missing variable or field (listing those there), a non-numeric
        variable, samples in columns (``(6, T)``), a wrong number of columns or rows,
        NaN or infinity, time not strictly increasing, or more than ``max_bytes``.
    ValueError
        For bad arguments (both or neither of ``t`` and ``rate``; a unit of the wrong
        quantity: a unit mismatch), naming them.
    """
    return read_mat(
        cls,
        path,
        t=t,
        rate=rate,
        wrench=wrench,
        pose=pose,
        joints=joints,
        params=params,
        param_units=param_units,
        quaternion=quaternion,
        units=units,
        channel_names=channel_names,
        metadata=metadata,
        max_bytes=max_bytes,
    )


def demonstration_from_csv(
    cls: type[Demonstration],
    path: str | os.PathLike,
    *,
    kind: str | None = None,
    params: Mapping[str, float] | None = None,
    param_units: Mapping[str, str] | None = None,
    metadata: Mapping[str, Any] | None = None,
    channels: Sequence[str] | None = None,
    ignore: Sequence[str] = (),
    delimiter: str = ",",
    max_bytes: int = MAX_ARCHIVE_BYTES,
    columns: Mapping[str, str] | None = None,
    time: str | None = None,
    rate: float | None = None,
    units: Mapping[str, str] | None = None,
) -> Demonstration:
    """Read one recording from a CSV file with a header row naming the columns.

    The accepted columns and the comment line are those of the module notes (CSV columns);
    any other column raises unless listed in ``ignore``: nothing is dropped silently. Columns
    ``roll, pitch, yaw`` (rad, or as ``units`` says; extrinsic x-y-z as in ROS, ``R = Rz(yaw)
    Ry(pitch) Rx(roll)``) may stand for ``qw, qx, qy, qz``: converted to the quaternion.

    Parameters
    ----------
    path : str or path-like
        The CSV file.
    kind : {"joint", "cartesian"}, optional
        Default: from the file's comment line, else inferred from the columns.
    params, param_units, metadata : dict, optional
        As in :class:`~asm.data.Demonstration`.
    channels : sequence of str, optional
        Extra column names to read as sensor channels (after the wrench columns).
    ignore : sequence of str, default=()
        Columns to skip deliberately.
    delimiter : str, default=","
        One character other than ``#``, a quote, a line break, a digit, a letter, ``.``,
        ``+`` or ``-``.
    max_bytes : int, default=MAX_ARCHIVE_BYTES
        Largest file read, in bytes (512 MiB), checked before reading.
    columns : dict of str to str, optional
        The file's column names -> asm's (e.g. ``{"force_x": "Fx", "pos_x": "x"}``),
        case-insensitive; unmapped columns keep their names. ``channels``, ``ignore``
        and the names above are asm's names (after renaming).
    time : str, optional
        The file's name of the time column (e.g. ``"timestamp"``), when it is neither
        ``t`` nor ``time``.
    rate : float, optional
        Sample rate in Hz of a file without a time column: the time stamps are
        ``k / rate`` (``k = 0, 1, ...``), and the metadata records ``sample_rate_hz``.
        Refused when the file has a ``t``/``time`` column (ignore it to use a rate).
    units : dict of str to str, optional
        Units of (some of) the file's columns, keyed by the file's names, e.g.
        ``{"time_ms": "ms", "pos_x": "mm", "Fx": "kN"}``: those columns are converted to
        asm's SI units (s, m, rad, N, N·m, m/s, rad/s, ...) and the metadata records
        ``source_units`` (asm name -> unit). Nothing is converted unless named here: a
        unit is never guessed. A unit of another quantity than the column holds (``mm``
        for ``Fx``; any unit for a quaternion component) is refused. Extra sensor
        channels take any listed unit and are converted to its SI unit. The units
        accepted are listed in :mod:`asm.data._units`.

    Raises
    ------
    TypeError
        If ``path`` is not a file name, ``delimiter`` not a string, or ``channels`` or
        ``ignore`` not a sequence of column names, or ``columns``/``units`` not a dict.
    FileNotFoundError
        If there is no such file (``IsADirectoryError`` for a folder).
    asm.persistence.FileFormatError
        If the file is empty, not UTF-8 text, larger than ``max_bytes``, its header line
        nests deeper than :data:`~asm.persistence.MAX_JSON_DEPTH` or holds a number beyond
        the float range, or it is truncated or modified: a file written by
        :meth:`Demonstration.to_csv` carries its row count and the CRC-32 of its rows in the comment
        line (see :mod:`asm.data._csv`); files without them load unchecked.
    ValueError
        If it is malformed (no header, ragged rows, non-numbers), names an unknown column,
        has no time column (and no ``rate``), a time column that does not strictly
        increase or a used column with NaN or infinity (naming the column and data row),
        or its content fails validation; if ``columns``, ``time`` or ``units`` name a
        column the file lacks, or a unit is unknown or of another quantity (``unit
        mismatch``). The message names the file.
    """
    return read_demonstration(
        cls,
        path,
        delimiter=delimiter,
        kind=kind,
        params=params,
        param_units=param_units,
        metadata=metadata,
        channels=channels,
        ignore=ignore,
        max_bytes=max_bytes,
        columns=columns,
        time=time,
        rate=rate,
        units=units,
    )
