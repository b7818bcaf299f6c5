"""LeRobot datasets (Hugging Face robot-learning datasets) as a library, one recording per episode.

A LeRobot dataset is a folder with ``meta/info.json`` and parquet files of frames. Two
layouts are read, told apart by ``codebase_version`` in ``info.json``:

v2.0 / v2.1
    One parquet file per episode at ``data_path`` (a template such as
    ``data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet``, where
    ``episode_chunk = episode_index // chunks_size``); the episodes are listed in
    ``meta/episodes.jsonl`` (one JSON object per line: ``episode_index``, ``tasks``,
    ``length`` and any other fields).
v3.0
    Several episodes per parquet file at ``data_path`` (``data/chunk-{chunk_index:03d}/
    file-{file_index:03d}.parquet``); the episodes are rows of the parquet files under
    ``meta/episodes/``, with ``episode_index``, ``length``, ``data/chunk_index`` and
    ``data/file_index`` (where its frames are) and any other columns. The frames of an
    episode are the rows of its file whose ``episode_index`` is the episode's.

``info.json`` gives the frame rate ``fps`` and the ``features``: each column's ``dtype`` and
``shape`` (e.g. ``{"dtype": "float32", "shape": [6]}``). The frames hold the features as
columns (a vector feature as a list column), with ``timestamp`` (seconds from the start of
the episode), ``frame_index`` and ``episode_index``. Images and videos are not read.

Only pyarrow is used (the ``lerobot`` extra); the ``lerobot`` package is not needed. Only the
columns asked for are read, and their uncompressed size (from the parquet metadata) is
bounded by ``max_bytes`` before anything is decompressed.

This module reads the frames: :func:`read_lerobot` chooses the episodes, reads the columns
asked for from their data files and builds a recording per episode. The dataset's layout
(``info.json``, the episode lists of both versions, the parquet helpers) is
:mod:`asm.data._lerobot_layout`.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from asm.data._csv_read import check_max_bytes
from asm.data._lerobot_layout import (
    DatasetInfo,
    episodes_v2,
    episodes_v3,
    is_list,
    open_parquet,
    pyarrow_modules,
    uncompressed_bytes,
)
from asm.data._mapped import assemble, check_roles, join_columns, resolve_params
from asm.persistence import MAX_ARCHIVE_BYTES, MAX_COUNT, FileFormatError

__all__ = ["read_lerobot"]


def _column(pa: Any, pc: Any, table: Any, key: str, width: int, where: str) -> NDArray:
    """Return a feature's column as a float ``(n, width)`` array, checked against its shape."""
    col = table.column(key).combine_chunks()
    n = len(col)
    if col.null_count:
        k = int(np.flatnonzero(col.is_null().to_numpy(zero_copy_only=False))[0])
        raise FileFormatError(f"{where}: feature {key!r}: missing value (null) in frame {k}")
    if is_list(col.type):
        lengths = pc.list_value_length(col).to_numpy(zero_copy_only=False)
        bad = np.flatnonzero(lengths != width)
        if bad.size:
            k = int(bad[0])
            raise FileFormatError(
                f"{where}: feature {key!r}: expected {width} values per frame (info.json "
                f"shape), got {int(lengths[k])} in frame {k}"
            )
        values = col.flatten()
        if values.null_count:
            raise FileFormatError(f"{where}: feature {key!r}: missing value (null) in a frame")
        if not (pa.types.is_integer(values.type) or pa.types.is_floating(values.type)):
            raise FileFormatError(f"{where}: feature {key!r}: expected numbers, got {values.type}")
        return values.to_numpy(zero_copy_only=False).astype(np.float64).reshape(n, width)
    if not (pa.types.is_integer(col.type) or pa.types.is_floating(col.type)):
        raise FileFormatError(f"{where}: feature {key!r}: expected numbers, got {col.type}")
    if width != 1:
        raise FileFormatError(
            f"{where}: feature {key!r}: expected {width} values per frame (info.json shape), "
            f"got one number per frame"
        )
    return col.to_numpy(zero_copy_only=False).astype(np.float64)[:, None]


def read_lerobot(
    cls: type,
    demo_cls: type,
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
) -> Any:
    """Read a LeRobot dataset (v2.x or v3.0) as a library, one recording per episode.

    See :meth:`asm.data.DemonstrationLibrary.from_lerobot` for the parameters.
    ``cls`` is the library's class, ``demo_cls`` the recordings'.
    """
    check_max_bytes(max_bytes)
    if not isinstance(root, str | os.PathLike):
        raise TypeError(f"root: expected a folder name, got {type(root).__name__}")
    root = Path(root)
    if not root.is_dir():
        raise FileNotFoundError(f"root: {os.fspath(root)!r} is not a folder (a LeRobot dataset)")
    roles = check_roles(wrench, pose, joints)
    if time is not None and not isinstance(time, str):
        raise TypeError(f"time: expected a feature name or None (use fps), got {time!r}")
    pa, pq, pc = pyarrow_modules()
    info = DatasetInfo(root, max_bytes)
    widths = {
        k: info.width(k, role) for role, keys in roles.items() if keys is not None for k in keys
    }
    if time is not None and time not in info.features:
        raise FileFormatError(
            f"{info.name}: time: no feature {time!r}; features are {sorted(info.features)} "
            f"(time=None uses frame_index / fps)"
        )
    time_col = time if time is not None else "frame_index"
    listed, used = (
        episodes_v3(root, info, max_bytes, pq)
        if info.version == "v3.0"
        else episodes_v2(root, info, max_bytes)
    )
    by_index = _index_episodes(root, listed)
    chosen = _choose_episodes(root, episodes, by_index)
    frame_params = _frame_params(params, by_index, chosen, info)
    columns = list(dict.fromkeys([time_col, *widths, *frame_params, "episode_index"]))
    # read each data file once (v3.0 packs several episodes per file)
    files = list(dict.fromkeys(by_index[e]["_file"] for e in chosen))
    tables = _read_tables(root, files, columns, info.size + used, max_bytes, pq)
    read = []
    for e in chosen:
        row = by_index[e]
        table = tables[row["_file"]]
        read.append(
            _read_episode(
                (pa, pc), root, e, row, table, roles, widths, time, frame_params, info.fps
            )
        )
    per_episode = resolve_params(
        params, chosen, [r[2] for r in read], [r[3] for r in read], what="episode"
    )
    if channel_names is None and len(roles["wrench"]) == 1:
        channel_names = info.names(roles["wrench"][0], widths[roles["wrench"][0]])
    demos = []
    for (t, got, _, where), p, e in zip(read, per_episode, chosen, strict=True):
        tasks = by_index[e].get("tasks")
        meta: dict[str, Any] = {
            "source": "lerobot",
            "codebase_version": info.version,
            "episode_index": e,
            "fps": info.fps,
        }
        if isinstance(tasks, list) and all(isinstance(s, str) for s in tasks):
            meta["tasks"] = tasks
        demos.append(
            assemble(
                demo_cls,
                where,
                t=t,
                time_key=time if time is not None else f"frame_index / fps ({info.fps:g} Hz)",
                wrench=got.get("wrench"),
                pose=got.get("pose"),
                joints=got.get("joints"),
                quaternion=quaternion,
                units=units,
                channel_names=channel_names,
                params=p,
                param_units=param_units,
                metadata=meta,
                seconds=time is None,
            )
        )
    return cls(demos, param_names)


def _index_episodes(root: Path, listed: list[dict[str, Any]]) -> dict[int, dict[str, Any]]:
    """Key the listed episodes by ``episode_index``; an episode listed twice is refused."""
    by_index = {}
    for row in listed:
        if row["episode_index"] in by_index:
            raise FileFormatError(
                f"{os.fspath(root)!r}: episode {row['episode_index']} is listed twice in the "
                f"episode metadata"
            )
        by_index[row["episode_index"]] = row
    return by_index


def _choose_episodes(
    root: Path, episodes: Sequence[int] | None, by_index: dict[int, dict[str, Any]]
) -> list[int]:
    """Return the episodes to read: all (sorted), or those of ``episodes=``, checked.

    Raises
    ------
    TypeError
        If ``episodes`` is not a list of integers.
    ValueError
        If it names an episode the dataset does not list.
    FileFormatError
        If the dataset lists no episodes, or more than :data:`MAX_COUNT`.
    """
    if episodes is None:
        chosen = sorted(by_index)
    else:
        if isinstance(episodes, str | bytes) or not isinstance(episodes, Sequence):
            raise TypeError(f"episodes: expected a list of episode indices, got {episodes!r}")
        bad = [e for e in episodes if isinstance(e, bool) or not isinstance(e, int | np.integer)]
        if bad:
            raise TypeError(f"episodes: expected episode indices (integers), got {bad[0]!r}")
        chosen = [int(e) for e in episodes]
        missing = [e for e in chosen if e not in by_index]
        if missing:
            raise ValueError(
                f"episodes: {missing[:10]} not in the dataset (it has episodes "
                f"{sorted(by_index)[:10]}{' ...' if len(by_index) > 10 else ''})"
            )
    if not chosen:
        raise FileFormatError(f"{os.fspath(root)!r}: the dataset lists no episodes")
    if len(chosen) > MAX_COUNT:
        raise FileFormatError(f"{os.fspath(root)!r}: more than {MAX_COUNT} episodes")
    return chosen


def _frame_params(
    params: Any, by_index: dict[int, dict[str, Any]], chosen: list[int], info: DatasetInfo
) -> list[str]:
    """Return the parameter names to look up in the frames (features the metadata lacks).

    Only when ``params`` is a list of names: those some chosen episode's metadata lacks and
    that are features of the dataset.
    """
    if isinstance(params, Sequence) and not isinstance(params, str | bytes):
        names = [p for p in params if isinstance(p, str)]
        if len(names) == len(params):
            return [
                p for p in names if any(p not in by_index[e] for e in chosen) and p in info.features
            ]
    return []


def _read_tables(
    root: Path, files: list[str], columns: list[str], total: int, max_bytes: int, pq: Any
) -> dict[str, Any]:
    """Read ``columns`` of the data files, after bounding their declared uncompressed size.

    Parameters
    ----------
    root : Path
        The dataset's folder.
    files : list of str
        The data files, relative to ``root``.
    columns : list of str
        The columns to read.
    total : int
        Bytes of metadata read so far (counted against ``max_bytes``).
    max_bytes : int
        Bound on the metadata and the columns' uncompressed size together.
    pq : module
        ``pyarrow.parquet``.

    Returns
    -------
    dict
        File -> its pyarrow table of ``columns``.

    Raises
    ------
    FileFormatError
        If a file lacks a column, the bound is exceeded, or a file is damaged.
    """
    opened = {}
    for rel in files:
        pf = open_parquet(pq, root / rel)
        names = pf.schema_arrow.names
        where = repr(os.fspath(root / rel))
        missing = [c for c in columns if c not in names]
        if missing:
            raise FileFormatError(
                f"{where}: missing column(s) {missing} (features of info.json); it has {names}"
            )
        total += uncompressed_bytes(pf, columns)
        if total > max_bytes:
            raise FileFormatError(
                f"{where}: the columns read are too large to load: with the metadata, more "
                f"than max_bytes={max_bytes} bytes uncompressed; pass a larger max_bytes"
            )
        opened[rel] = pf
    tables = {}
    for rel, pf in opened.items():
        try:
            tables[rel] = pf.read(columns=columns)
        except Exception as exc:  # ArrowInvalid, OSError: a damaged file
            raise FileFormatError(f"{os.fspath(root / rel)!r} is damaged: {exc}") from None
    return tables


def _read_episode(
    arrow: tuple[Any, Any],
    root: Path,
    e: int,
    row: dict[str, Any],
    table: Any,
    roles: dict[str, list[str] | None],
    widths: dict[str, int],
    time: str | None,
    frame_params: list[str],
    fps: float,
) -> tuple[NDArray, dict[str, tuple[str, NDArray]], dict[str, Any], str]:
    """Take one episode's frames from its file's table and read its arrays by role.

    Parameters
    ----------
    arrow : (module, module)
        ``pyarrow`` and ``pyarrow.compute``.
    root : Path
        The dataset's folder.
    e : int
        The episode's index.
    row : dict
        Its metadata (the episode list's row, with ``_file``).
    table : pyarrow.Table
        The columns read of its data file.
    roles : dict
        The feature names by role (``wrench``, ``pose``, ``joints``).
    widths : dict of str to int
        Values per frame of each feature.
    time : str or None
        The time feature; ``None``: ``frame_index / fps``.
    frame_params : list of str
        Task parameters read from the frames (constant over the episode).
    fps : float
        The frame rate (Hz).

    Returns
    -------
    t : ndarray of shape (T,)
    got : dict
        Role -> (the keys joined with ``+``, the ``(T, k)`` array).
    scalars : dict
        The episode's numeric metadata and frame parameters.
    where : str
        The file and episode, for the messages.

    Raises
    ------
    FileFormatError
        If the episode has fewer than 2 frames or not the length its metadata says, a
        column does not match its feature, or a frame parameter is not constant.
    """
    pa, pc = arrow
    rel = row["_file"]
    where = f"{os.fspath(root / rel)!r} episode {e}"
    ep_col = table.column("episode_index").to_numpy(zero_copy_only=False)
    rows = np.flatnonzero(ep_col == e)
    if rows.size < 2:
        raise FileFormatError(
            f"{where}: expected at least 2 frames with episode_index {e}, got {rows.size}"
        )
    part = table.take(pa.array(rows))
    length = row.get("length")
    if isinstance(length, int) and not isinstance(length, bool) and length != rows.size:
        raise FileFormatError(
            f"{where}: the episode metadata says length {length}, the file has {rows.size} frames"
        )
    t_key = time if time is not None else "frame_index"
    t = _column(pa, pc, part, t_key, 1, where)[:, 0]
    if time is None:
        t = t / fps
    got = {
        role: (
            "+".join(keys),
            join_columns(
                where, keys, [_column(pa, pc, part, k, widths[k], where) for k in keys], role
            ),
        )
        for role, keys in roles.items()
        if keys is not None
    }
    scalars = {
        k: v
        for k, v in row.items()
        if not k.startswith("_") and isinstance(v, int | float) and not isinstance(v, bool)
    }
    for p in frame_params:
        if p not in scalars:
            col = _column(pa, pc, part, p, 1, where)[:, 0]
            if np.any(col != col[0]):
                raise FileFormatError(
                    f"{where}: task parameter {p!r}: the frames' values are not constant "
                    f"over the episode ({col.min()!r} .. {col.max()!r})"
                )
            scalars[p] = float(col[0])
    return t, got, scalars, where
