"""The files of a library: other tools' datasets (LeRobot, robomimic, MATLAB) and CSV folders.

The readers and the writer behind :meth:`DemonstrationLibrary.from_lerobot`,
:meth:`~DemonstrationLibrary.from_robomimic`, :meth:`~DemonstrationLibrary.from_mat`,
:meth:`~DemonstrationLibrary.from_csv` and :meth:`~DemonstrationLibrary.to_csv`, with their
documentation (the parameters, the metadata, the errors). The formats are read by
:mod:`asm.data._lerobot`, :mod:`asm.data._robomimic`, :mod:`asm.data._matlab` and
:mod:`asm.data._csv`; the files of one recording are :mod:`asm.data._recording_files`.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from asm.data._bags import demonstration_from_rosbag
from asm.data._csv import csv_files
from asm.data._lerobot import read_lerobot
from asm.data._matlab import read_mat_library
from asm.data._recording import Demonstration
from asm.data._robomimic import read_robomimic
from asm.data._rosbag_read import read_bags
from asm.persistence import MAX_ARCHIVE_BYTES

if TYPE_CHECKING:
    from asm.data._library import DemonstrationLibrary

__all__ = [
    "library_from_csv",
    "library_from_lerobot",
    "library_from_mat",
    "library_from_robomimic",
    "library_from_rosbags",
    "library_to_csv",
]


def library_from_lerobot(
    cls: type[DemonstrationLibrary],
    root: str | os.PathLike,
    *,
    wrench: str | Sequence[str],
    pose: str | Sequence[str] | None = None,
    joints: str | Sequence[str] | None = None,
    params: Any = None,
    param_names: Sequence[str] | None = None,
    param_units: Mapping[str, str] | None = None,
    episodes: Sequence[int] | None = None,
    time: str | None = "timestamp",
    quaternion: str = "wxyz",
    units: Mapping[str, str] | None = None,
    channel_names: Sequence[str] | None = None,
    max_bytes: int = MAX_ARCHIVE_BYTES,
) -> DemonstrationLibrary:
    """Read a LeRobot dataset (layout v2.0, v2.1 or v3.0), one recording per episode.

    Needs the ``lerobot`` extra (pyarrow); layouts: :mod:`asm.data._lerobot`; no images or videos.

    Parameters
    ----------
    root : str or path-like
        The dataset's folder (holding ``meta/info.json``).
    wrench : str or list of str
        Feature(s) of ``info.json`` holding the wrench, e.g. ``"observation.wrench"``
        (6 values ``[Fx, Fy, Fz, Mx, My, Mz]`` in N and N·m, or 3 forces), or
        ``["observation.force", "observation.torque"]`` (columns joined in order).
    pose : str or list of str, optional
        Feature(s) holding the pose ``[x, y, z, qw, qx, qy, qz]`` (m; see
        ``quaternion``): a Cartesian library.
    joints : str or list of str, optional
        Feature(s) holding joint angles (rad): a joint-space library. At most one of
        ``pose`` and ``joints``; neither gives force-only recordings.
    params : list of str, dict, or list of dict, optional
        Task parameters of each episode: a list of names read from the episode
        metadata (``meta/episodes.jsonl`` fields in v2, ``meta/episodes/`` columns in
        v3.0), or else from a feature constant over the episode's frames; a dict
        ``episode_index -> {name: value}`` (a table); or one dict per episode read.
    param_names, param_units
        As in :class:`~asm.data.DemonstrationLibrary` and :class:`~asm.data.Demonstration`.
    episodes : list of int, optional
        The episode indices to read, in this order; default all, sorted.
    time : str or None, default="timestamp"
        Feature holding the time stamps (s, from the start of the episode); ``None``
        uses ``frame_index / fps``.
    quaternion : {"wxyz", "xyzw", "rpy"}, default="wxyz"
        Quaternion order (``"xyzw"`` is reordered), or ``"rpy"``: roll, pitch, yaw (from_mat).
    units : dict of str to str, optional
        Units the dataset holds, by quantity: ``time``, ``length``, ``angle``,
        ``force``, ``torque`` (e.g. ``{"length": "mm", "torque": "N·mm"}``), converted
        to SI; never guessed (see :mod:`asm.data._units`).
    channel_names : sequence of str, optional
        Names of the wrench columns. Default: ``Fx .. Mz`` for 6 values, ``Fx, Fy, Fz``
        for 3, else the feature's ``names`` in ``info.json`` (a list of as many
        distinct strings); required when none of these applies.
    max_bytes : int, default=MAX_ARCHIVE_BYTES
        Largest uncompressed size of the columns read (the parquet metadata's, checked
        before reading) and of the JSON metadata files.

    Returns
    -------
    DemonstrationLibrary
        Each recording's metadata holds ``source="lerobot"``, ``codebase_version``,
        ``episode_index``, ``fps`` and the episode's ``tasks``.

    Raises
    ------
    ImportError
        Without pyarrow (naming the ``lerobot`` extra).
    FileNotFoundError
        If ``root``, ``meta/info.json``, the episode metadata or a data file is missing.
    asm.persistence.FileFormatError
        Naming the file (and episode), the field or key and what was expected: an
        unknown ``codebase_version``, a missing field of ``info.json``, a key that is
        no feature (listing them) or not numeric, a column missing from a data file, a
        frame whose vector does not have the feature's shape, a null, NaN or
        infinity, time not strictly increasing, an episode whose frame count differs
        from its ``length``, a missing task parameter, or more than ``max_bytes``.
    ValueError
        For bad arguments, naming them (``units`` of the wrong quantity: a mismatch).
    """
    return read_lerobot(
        cls,
        Demonstration,
        root,
        wrench=wrench,
        pose=pose,
        joints=joints,
        params=params,
        param_names=param_names,
        param_units=param_units,
        episodes=episodes,
        time=time,
        quaternion=quaternion,
        units=units,
        channel_names=channel_names,
        max_bytes=max_bytes,
    )


def library_from_robomimic(
    cls: type[DemonstrationLibrary],
    path: str | os.PathLike,
    *,
    wrench: str | Sequence[str],
    pose: str | Sequence[str] | None = None,
    joints: str | Sequence[str] | None = None,
    params: Any = None,
    param_names: Sequence[str] | None = None,
    param_units: Mapping[str, str] | None = None,
    demos: Sequence[str] | None = None,
    filter_key: str | None = None,
    rate: float | None = None,
    time: str | None = None,
    quaternion: str = "wxyz",
    units: Mapping[str, str] | None = None,
    channel_names: Sequence[str] | None = None,
    max_bytes: int = MAX_ARCHIVE_BYTES,
) -> DemonstrationLibrary:
    """Read a robomimic HDF5 file, one recording per demo (``data/demo_N``).

    Needs the ``hdf5`` extra (h5py); the layout is described in :mod:`asm.data._robomimic`.

    Parameters
    ----------
    path : str or path-like
        The ``.hdf5`` file.
    wrench : str or list of str
        Dataset(s) inside each demo's group holding the wrench, e.g. ``"obs/ft"``
        (``[Fx, Fy, Fz, Mx, My, Mz]``, N and N·m, or 3 forces) or
        ``["obs/force", "obs/torque"]`` (columns joined in order).
    pose : str or list of str, optional
        The pose ``[x, y, z, qw, qx, qy, qz]``, e.g.
        ``["obs/robot0_eef_pos", "obs/robot0_eef_quat"]`` with ``quaternion="xyzw"``
        (robosuite's order): a Cartesian library.
    joints : str or list of str, optional
        Joint angles (rad), e.g. ``"obs/robot0_joint_pos"``: a joint-space library.
    params : list of str, dict, or list of dict, optional
        Task parameters: names of each demo group's numeric attributes; a dict
        ``demo name -> {name: value}``; or one dict per demo read.
    param_names, param_units
        As in :class:`~asm.data.DemonstrationLibrary` and :class:`~asm.data.Demonstration`.
    demos : list of str, optional
        Demo names to read, in this order; default all ``demo_N``, by ``N``.
    filter_key : str, optional
        Read the demos listed in ``mask/<filter_key>`` (e.g. ``"train"``).
    rate : float, optional
        Sample rate (Hz); default the file's ``env_args`` ``env_kwargs.control_freq``.
    time : str, optional
        A dataset of time stamps instead of a rate (s, or ``units["time"]``).
    quaternion : {"wxyz", "xyzw", "rpy"}, default="wxyz"
        Order of the quaternion in the pose, or ``"rpy"``: ``[x, y, z, roll, pitch, yaw]``
        (rad or ``units["angle"]``; extrinsic x-y-z, as in ROS: see ``from_mat``).
    units : dict of str to str, optional
        Units the file holds, by quantity (``time``, ``length``, ``angle``, ``force``,
        ``torque``), converted to SI; never guessed.
    channel_names : sequence of str, optional
        Names of the wrench columns; required unless it has 6 or 3.
    max_bytes : int, default=MAX_ARCHIVE_BYTES
        Largest total size of the datasets read (declared shape x item size, checked
        before reading).

    Returns
    -------
    DemonstrationLibrary
        Metadata: ``source="robomimic"``, ``demo``, ``sample_rate_hz``, ``env_name`` (if any).

    Raises
    ------
    ImportError, FileNotFoundError
        Without h5py (naming the ``hdf5`` extra); if there is no such file.
    asm.persistence.FileFormatError
        Naming the file, the demo, the key and what was expected: not an HDF5 file, no
        ``data`` group, a missing demo, filter key or dataset (listing the demo's
        keys), a non-numeric dataset, rows that differ between datasets or from
        ``num_samples``, a wrong number of columns, NaN or infinity, time not strictly
        increasing, no rate, a declared ``units`` attribute that disagrees (a unit
        mismatch), a missing task parameter, or more than ``max_bytes``.
    ValueError
        For bad arguments, naming them.
    """
    return read_robomimic(
        cls,
        Demonstration,
        path,
        wrench=wrench,
        pose=pose,
        joints=joints,
        params=params,
        param_names=param_names,
        param_units=param_units,
        demos=demos,
        filter_key=filter_key,
        rate=rate,
        time=time,
        quaternion=quaternion,
        units=units,
        channel_names=channel_names,
        max_bytes=max_bytes,
    )


def library_from_mat(
    cls: type[DemonstrationLibrary],
    path: str | os.PathLike,
    *,
    trials: str,
    t: str | None = None,
    rate: float | None = None,
    wrench: str | Sequence[str] | None = None,
    pose: str | Sequence[str] | None = None,
    joints: str | Sequence[str] | None = None,
    params: Any = None,
    param_names: Sequence[str] | None = None,
    param_units: Mapping[str, str] | None = None,
    quaternion: str = "wxyz",
    units: Mapping[str, str] | None = None,
    channel_names: Sequence[str] | None = None,
    max_bytes: int = MAX_ARCHIVE_BYTES,
) -> DemonstrationLibrary:
    """Read the trials of one MATLAB ``.mat`` file, one recording per trial.

    The trials are a struct array (``trials(i).ft``) or a cell array of structs
    (``trials{i}.ft``), named by ``trials``; ``t``, ``wrench``, ``pose`` and ``joints``
    name fields of each trial (dotted paths reach nested structs). Everything else is
    as in :meth:`~asm.data.Demonstration.from_mat` (v7.3 files need the ``hdf5`` extra).

    Parameters
    ----------
    path : str or path-like
        The ``.mat`` file.
    trials : str
        Variable (or dotted path) holding the trials.
    t, rate, wrench, pose, joints, quaternion, units, channel_names, max_bytes
        As in :meth:`~asm.data.Demonstration.from_mat`, the names being fields of a trial.
    params : list of str, dict, or list of dict, optional
        Task parameters: names of scalar fields of each trial (``["depth"]``); a dict
        ``trial number (0-based) -> {name: value}``; or one dict per trial.
    param_names, param_units
        As in :class:`~asm.data.DemonstrationLibrary` and :class:`~asm.data.Demonstration`.

    Returns
    -------
    DemonstrationLibrary
        Each recording's metadata holds ``source="mat"`` and ``trial`` (1-based, as
        MATLAB numbers them).

    Raises
    ------
    asm.persistence.FileFormatError
        As :meth:`~asm.data.Demonstration.from_mat`, naming the trial (``trials(2)``); also if
        ``trials`` is neither a struct array nor a cell array of structs.
    """
    return read_mat_library(
        cls,
        Demonstration,
        path,
        trials=trials,
        t=t,
        rate=rate,
        wrench=wrench,
        pose=pose,
        joints=joints,
        params=params,
        param_names=param_names,
        param_units=param_units,
        quaternion=quaternion,
        units=units,
        channel_names=channel_names,
        max_bytes=max_bytes,
    )


def library_from_csv(
    cls: type[DemonstrationLibrary],
    paths: str | os.PathLike | Iterable[str | os.PathLike],
    *,
    params: Sequence[Mapping[str, float]] | Mapping[str, Mapping[str, float]] | None = None,
    param_names: Sequence[str] | None = None,
    pattern: str = "*.csv",
    **kwargs: Any,
) -> DemonstrationLibrary:
    """Read one recording per CSV file (see :meth:`~asm.data.Demonstration.from_csv`).

    Parameters
    ----------
    paths : path or iterable of paths
        A folder (its files matching ``pattern``, sorted by name) or a list of files.
    params : list of dict, or dict of file stem -> dict, optional
        Task parameters of each file (aligned with the sorted files, or keyed by the file
        name without extension). Default: from each file's comment line.
    param_names : sequence of str, optional
        As in :class:`~asm.data.DemonstrationLibrary`.
    pattern : str, default="*.csv"
        Glob pattern used when ``paths`` is a folder.
    **kwargs
        Passed to :meth:`~asm.data.Demonstration.from_csv` (``kind``, ``param_units``, ``channels``,
        ``ignore``, ``delimiter``, ``max_bytes``).
    """
    files, per_file = csv_files(paths, pattern, params)
    demos = [
        Demonstration.from_csv(f, params=pp, **kwargs)
        for f, pp in zip(files, per_file, strict=True)
    ]
    return cls(demos, param_names)


def library_to_csv(
    library: DemonstrationLibrary,
    folder: str | os.PathLike,
    *,
    stem: str = "demo",
    max_bytes: int = MAX_ARCHIVE_BYTES,
) -> list[Path]:
    """Write each recording to ``folder/<stem><i>.csv`` (zero-padded, sorted order).

    Parameters
    ----------
    library : DemonstrationLibrary
        The recordings.
    folder : str or path-like
        Created (with its parents) when missing.
    stem : str, default="demo"
        Start of the file names: a non-empty name without path separators.
    max_bytes : int, default=MAX_ARCHIVE_BYTES
        Largest file (bytes), as for :meth:`~asm.data.Demonstration.to_csv`.

    Returns
    -------
    list of Path
        The files, each written whole (see :meth:`~asm.data.Demonstration.to_csv`).
    """
    if not isinstance(folder, str | os.PathLike):
        raise TypeError(f"folder: expected a folder name, got {type(folder).__name__}")
    if not isinstance(stem, str):
        raise TypeError(f"stem: expected a string, got {type(stem).__name__}")
    if not stem or any(c in stem for c in ("/", "\\", os.sep)) or stem in (".", ".."):
        raise ValueError(f"stem: expected a file name start without separators, got {stem!r}")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    width = max(3, len(str(len(library))))
    return [
        d.to_csv(folder / f"{stem}{i:0{width}d}.csv", max_bytes=max_bytes)
        for i, d in enumerate(library)
    ]


def library_from_rosbags(
    cls: type[DemonstrationLibrary],
    paths: Iterable[str | os.PathLike],
    *,
    params: Any,
    param_names: Sequence[str] | None = None,
    **kwargs: Any,
) -> DemonstrationLibrary:
    """Read several ROS 1 / ROS 2 bags, one recording each (needs the ``ros`` extra).

    Parameters
    ----------
    paths : iterable of str or os.PathLike
        The bags, in library order.
    params : sequence of dict, callable or None
        The task parameters of each bag: one dict per bag, or ``f(path) -> dict``.
    param_names : sequence of str, optional
        Task parameters of the library's table.
    **kwargs
        ``wrench_topic`` (required), ``pose_topic``, ``joint_topic``, ``rate``,
        ``joint_names``, ``max_gap``, ``tf_frames``, ``tf_topics``, ``time_source``,
        ``marker_topic``: see :func:`asm.rosbag.read_rosbags`.

    Returns
    -------
    DemonstrationLibrary

    Raises
    ------
    ValueError
        If ``paths`` is one path (a str or path-like, not a list of them) or not iterable;
        the other errors of :func:`asm.rosbag.read_rosbags`.
    """
    if isinstance(paths, str | bytes | os.PathLike) or not isinstance(paths, Iterable):
        raise ValueError(
            f"paths: expected an iterable of bag paths (e.g. a list), got {type(paths).__name__} "
            f"{paths!r}"
        )
    read = functools.partial(demonstration_from_rosbag, Demonstration)
    return cls(read_bags(read, list(paths), params, param_names, kwargs), param_names=param_names)
