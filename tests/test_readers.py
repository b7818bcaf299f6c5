"""Readers of other tools' formats: CSV with a column map, LeRobot, robomimic HDF5, MATLAB .mat.

Each file is written here with the format's own writer (csv, pyarrow.parquet, h5py,
scipy.io.savemat), read back and checked value by value; broken files give the documented
errors. Tests of an optional reader skip only when its extra is not installed.
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
import scipy.io as sio

from asm.data import Demonstration, DemonstrationLibrary
from asm.persistence import FileFormatError

try:
    import pyarrow as pa
    import pyarrow.parquet as pq
except ImportError:  # the 'lerobot' extra
    pa = pq = None
try:
    import h5py
except ImportError:  # the 'hdf5' extra
    h5py = None

needs_pyarrow = pytest.mark.skipif(pa is None, reason="the 'lerobot' extra (pyarrow) is missing")
needs_h5py = pytest.mark.skipif(h5py is None, reason="the 'hdf5' extra (h5py) is missing")

# ----------------------------------------------------------------------------- data


def _episode(k, T, fps=20.0):
    """Known frames of episode ``k``: a wrench, a pose (unit quaternions) and 3 joints."""
    i = np.arange(T)
    t = (i / fps).astype(np.float32)
    wrench = np.column_stack([np.sin(0.1 * i + c + k) * (c + 1) for c in range(6)])
    angle = 0.05 * i + 0.2 * k
    quat_wxyz = np.column_stack(
        [np.cos(angle / 2), np.zeros(T), np.zeros(T), np.sin(angle / 2)]
    )  # about z
    pos = np.column_stack([0.01 * i, 0.1 * k + 0.0 * i, 0.3 - 0.001 * i])
    joints = np.column_stack([0.01 * i + k, np.cos(0.02 * i), -0.5 + 0.0 * i])
    return {
        "t": t,
        "wrench": wrench.astype(np.float32),
        "pose": np.hstack([pos, quat_wxyz]).astype(np.float32),
        "joints": joints.astype(np.float32),
    }


def _write_csv(path, header, rows):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return path


# ----------------------------------------------------------------------------- CSV


def test_csv_without_a_time_column_reads_at_a_fixed_rate(tmp_path):
    force = [[1.5, -2.0, 3.25], [1.75, -2.5, 3.0], [2.0, -3.0, 2.75], [2.25, -3.5, 2.5]]
    p = _write_csv(tmp_path / "board.csv", ["Fx", "Fy", "Fz"], force)
    with pytest.raises(ValueError, match=r"board\.csv'.*no time column.*rate="):
        Demonstration.from_csv(p)
    d = Demonstration.from_csv(p, rate=20)
    np.testing.assert_array_equal(d.t, [0.0, 0.05, 0.1, 0.15])
    np.testing.assert_array_equal(d.wrench, force)
    assert d.channel_names == ("Fx", "Fy", "Fz")
    assert d.metadata == {"sample_rate_hz": 20.0}
    # a file that has a time column: rate= is refused (not silently preferred)
    q = _write_csv(tmp_path / "timed.csv", ["t", "Fx"], [[0, 1], [1, 2]])
    with pytest.raises(ValueError, match=r"rate: the file has a time column 't'"):
        Demonstration.from_csv(q, rate=20)
    skipped = Demonstration.from_csv(q, rate=4, ignore=["t"])  # its time column set aside
    np.testing.assert_array_equal(skipped.t, [0.0, 0.25])
    for bad in (0, -1, math.inf, math.nan):
        with pytest.raises(ValueError, match=r"^rate: expected a finite positive"):
            Demonstration.from_csv(p, rate=bad)
    with pytest.raises(TypeError, match=r"^rate: "):
        Demonstration.from_csv(p, rate="20")


def test_csv_column_map_time_column_and_units(tmp_path):
    header = ["stamp_ms", "px_mm", "py_mm", "pz_mm", "w", "i", "j", "k"]
    header += ["force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z"]
    rows = [
        [0, 100, 200, 300, 1, 0, 0, 0, 1, 2, 3, 400, 500, 600],
        [10, 110, 200, 290, 1, 0, 0, 0, 2, 2, 3, 400, 500, 600],
        [25, 120, 200, 280, 1, 0, 0, 0, 3, 2, 3, 400, 500, 600],
    ]
    p = _write_csv(tmp_path / "tool.csv", header, rows)
    columns = {"px_mm": "x", "py_mm": "y", "pz_mm": "z", "w": "qw", "i": "qx", "j": "qy"}
    columns |= {"k": "qz", "force_x": "Fx", "force_y": "Fy", "force_z": "Fz"}
    columns |= {"torque_x": "Mx", "torque_y": "My", "torque_z": "Mz"}
    units = {"stamp_ms": "ms", "px_mm": "mm", "py_mm": "mm", "pz_mm": "mm"}
    units |= {"torque_x": "N·mm", "torque_y": "Nmm", "torque_z": "N mm"}
    d = Demonstration.from_csv(p, columns=columns, time="stamp_ms", units=units)
    assert d.kind == "cartesian"
    np.testing.assert_allclose(d.t, [0.0, 0.010, 0.025], rtol=0, atol=1e-15)
    np.testing.assert_allclose(d.positions[:, 0], [0.1, 0.11, 0.12], rtol=1e-15)
    np.testing.assert_allclose(d.positions[:, 2], [0.3, 0.29, 0.28], rtol=1e-15)
    np.testing.assert_array_equal(d.wrench[:, :3], [[1, 2, 3], [2, 2, 3], [3, 2, 3]])
    np.testing.assert_allclose(d.wrench[:, 3:], [[0.4, 0.5, 0.6]] * 3, rtol=1e-15)
    assert d.channel_names == ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
    assert d.metadata["source_units"] == {
        "stamp_ms": "ms",
        "x": "mm",
        "y": "mm",
        "z": "mm",
        "Mx": "N·mm",
        "My": "Nmm",
        "Mz": "N mm",
    }
    # without units: the same numbers, unconverted (a unit is never guessed)
    raw = Demonstration.from_csv(p, columns=columns, time="stamp_ms")
    np.testing.assert_array_equal(raw.t, [0.0, 10.0, 25.0])
    np.testing.assert_array_equal(raw.positions[:, 0], [100.0, 110.0, 120.0])
    assert "source_units" not in raw.metadata


def test_csv_reader_errors_name_the_column(tmp_path):
    p = _write_csv(tmp_path / "f.csv", ["time", "force_x"], [[0, 1], [1, 2], [2, 3]])
    with pytest.raises(ValueError, match=r"f\.csv'.*unknown column\(s\) \['force_x'\]"):
        Demonstration.from_csv(p)
    with pytest.raises(ValueError, match=r"columns: 'fx_missing' is not a column of the file"):
        Demonstration.from_csv(p, columns={"fx_missing": "Fx"})
    with pytest.raises(ValueError, match=r"columns: 'force_x' -> 'time' gives a name"):
        Demonstration.from_csv(p, columns={"force_x": "time"})
    with pytest.raises(TypeError, match=r"^columns: expected a dict"):
        Demonstration.from_csv(p, columns=["force_x"])
    with pytest.raises(ValueError, match=r"time: 'stamp' is not a column of the file"):
        Demonstration.from_csv(p, time="stamp", columns={"force_x": "Fx"})
    # unit mismatch: a length unit for a force, any unit for a quaternion component
    with pytest.raises(ValueError, match=r"units\['force_x'\] \(column 'Fx'\): unit mismatch: "):
        Demonstration.from_csv(p, columns={"force_x": "Fx"}, units={"force_x": "mm"})
    with pytest.raises(ValueError, match=r"units\['time'\].*unit mismatch: 'N' is a force"):
        Demonstration.from_csv(p, columns={"force_x": "Fx"}, units={"time": "N"})
    with pytest.raises(ValueError, match=r"units\['force_x'\].*unknown unit 'lbf'"):
        Demonstration.from_csv(p, columns={"force_x": "Fx"}, units={"force_x": "lbf"})
    with pytest.raises(ValueError, match=r"units: 'nope' is not a column"):
        Demonstration.from_csv(p, columns={"force_x": "Fx"}, units={"nope": "N"})
    q = _write_csv(tmp_path / "quat.csv", ["t", "x", "y", "z", "qw", "qx", "qy", "qz"], [])
    q.write_text(q.read_text() + "0,0,0,0,1,0,0,0\n1,0,0,0,1,0,0,0\n")
    with pytest.raises(ValueError, match=r"units\['qw'\].*has no unit"):
        Demonstration.from_csv(q, units={"qw": "rad"})
    # a time column that goes back, a NaN: the column and the data row are named
    r = _write_csv(tmp_path / "back.csv", ["stamp", "Fx"], [[0, 1], [2, 2], [1, 3]])
    with pytest.raises(
        ValueError,
        match=r"back\.csv'.*time column 'stamp': must be strictly increasing; data "
        r"row 2 \(1\.0\) is not after data row 1 \(2\.0\)",
    ):
        Demonstration.from_csv(r, time="stamp")
    n = _write_csv(tmp_path / "nan.csv", ["t", "force_x"], [[0, 1], [1, "nan"], [2, 3]])
    with pytest.raises(ValueError, match=r"nan\.csv'.*column 'force_x'.*nan in data row 1"):
        Demonstration.from_csv(n, columns={"force_x": "Fx"})


def test_library_from_csv_passes_the_column_map_and_rate(tmp_path):
    for k in range(2):
        _write_csv(tmp_path / f"run{k}.csv", ["f"], [[k], [k + 1], [k + 2]])
    lib = DemonstrationLibrary.from_csv(
        tmp_path,
        params=[{"depth": 0.1}, {"depth": 0.2}],
        columns={"f": "Fz"},
        rate=10,
    )
    assert len(lib) == 2 and lib.channel_names == ("Fz",)
    np.testing.assert_array_equal(lib[1].wrench[:, 0], [1, 2, 3])
    np.testing.assert_array_equal(lib[1].t, [0.0, 0.1, 0.2])


# ----------------------------------------------------------------------------- LeRobot


FEATURES = {
    "observation.wrench": {"dtype": "float32", "shape": [6], "names": None},
    "observation.state": {"dtype": "float32", "shape": [3], "names": ["j0", "j1", "j2"]},
    "observation.pose": {"dtype": "float32", "shape": [7], "names": None},
    "observation.image": {"dtype": "video", "shape": [3, 8, 8], "names": ["c", "h", "w"]},
    "timestamp": {"dtype": "float32", "shape": [1], "names": None},
    "frame_index": {"dtype": "int64", "shape": [1], "names": None},
    "episode_index": {"dtype": "int64", "shape": [1], "names": None},
    "index": {"dtype": "int64", "shape": [1], "names": None},
    "task_index": {"dtype": "int64", "shape": [1], "names": None},
}
LENGTHS = (5, 7, 4)
DEPTHS = (0.11, 0.13, 0.15)


def _frames(episodes, start=0):
    """A pyarrow table of the frames of ``episodes`` (list columns for vector features)."""
    cols = {k: [] for k in ("wrench", "state", "pose", "t", "frame", "ep", "index")}
    index = start
    for k in episodes:
        e = _episode(k, LENGTHS[k])
        for i in range(LENGTHS[k]):
            cols["wrench"].append(e["wrench"][i].tolist())
            cols["state"].append(e["joints"][i].tolist())
            cols["pose"].append(e["pose"][i].tolist())
            cols["t"].append(float(e["t"][i]))
            cols["frame"].append(i)
            cols["ep"].append(k)
            cols["index"].append(index)
            index += 1
    f32 = pa.float32()
    return pa.table(
        {
            "observation.wrench": pa.array(cols["wrench"], pa.list_(f32, 6)),
            "observation.state": pa.array(cols["state"], pa.list_(f32)),
            "observation.pose": pa.array(cols["pose"], pa.list_(f32, 7)),
            "timestamp": pa.array(cols["t"], f32),
            "frame_index": pa.array(cols["frame"], pa.int64()),
            "episode_index": pa.array(cols["ep"], pa.int64()),
            "index": pa.array(cols["index"], pa.int64()),
            "task_index": pa.array([0] * len(cols["t"]), pa.int64()),
        }
    )


def _info(version, **extra):
    info = {
        "codebase_version": version,
        "robot_type": "synthetic",
        "total_episodes": 3,
        "total_frames": sum(LENGTHS),
        "total_tasks": 1,
        "chunks_size": 1000,
        "fps": 20,
        "splits": {"train": "0:3"},
        "features": FEATURES,
    }
    if version == "v3.0":
        info["data_path"] = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
        info["video_path"] = "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4"
    else:
        info["data_path"] = "data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet"
        info["video_path"] = (
            "videos/chunk-{episode_chunk:03d}/{video_key}/episode_{episode_index:06d}.mp4"
        )
    info.update(extra)
    return info


def write_lerobot_v21(root):
    """A v2.1 dataset: one parquet file per episode, meta/episodes.jsonl with a 'depth'."""
    (root / "meta").mkdir(parents=True)
    (root / "data" / "chunk-000").mkdir(parents=True)
    (root / "meta" / "info.json").write_text(json.dumps(_info("v2.1"), indent=4))
    lines = [
        json.dumps({"episode_index": k, "tasks": ["insert the peg"], "length": n, "depth": d})
        for k, (n, d) in enumerate(zip(LENGTHS, DEPTHS, strict=True))
    ]
    (root / "meta" / "episodes.jsonl").write_text("\n".join(lines) + "\n")
    (root / "meta" / "tasks.jsonl").write_text('{"task_index": 0, "task": "insert the peg"}\n')
    start = 0
    for k in range(3):
        pq.write_table(_frames([k], start), root / f"data/chunk-000/episode_{k:06d}.parquet")
        start += LENGTHS[k]
    return root


def write_lerobot_v30(root):
    """A v3.0 dataset: episodes 0 and 1 in file-000, episode 2 in file-001 (meta/episodes/)."""
    (root / "meta" / "episodes" / "chunk-000").mkdir(parents=True)
    (root / "data" / "chunk-000").mkdir(parents=True)
    (root / "meta" / "info.json").write_text(json.dumps(_info("v3.0"), indent=4))
    pq.write_table(_frames([0, 1], 0), root / "data/chunk-000/file-000.parquet")
    pq.write_table(_frames([2], LENGTHS[0] + LENGTHS[1]), root / "data/chunk-000/file-001.parquet")
    starts = np.cumsum((0, *LENGTHS))
    episodes = pa.table(
        {
            "episode_index": pa.array([0, 1, 2], pa.int64()),
            "tasks": pa.array([["insert the peg"]] * 3, pa.list_(pa.string())),
            "length": pa.array(list(LENGTHS), pa.int64()),
            "data/chunk_index": pa.array([0, 0, 0], pa.int64()),
            "data/file_index": pa.array([0, 0, 1], pa.int64()),
            "dataset_from_index": pa.array(starts[:3].tolist(), pa.int64()),
            "dataset_to_index": pa.array(starts[1:].tolist(), pa.int64()),
            "depth": pa.array(list(DEPTHS), pa.float64()),
            "stats/observation.wrench/mean": pa.array([[0.0] * 6] * 3, pa.list_(pa.float64())),
        }
    )
    pq.write_table(episodes, root / "meta/episodes/chunk-000/file-000.parquet")
    pq.write_table(
        pa.table({"task_index": [0], "task": ["insert the peg"]}), root / "meta/tasks.parquet"
    )
    return root


def _check_lerobot_library(lib, kind):
    assert len(lib) == 3 and lib.kind == kind and lib.param_names == ("depth",)
    np.testing.assert_array_equal(lib.params_array()[:, 0], DEPTHS)
    for k, d in enumerate(lib):
        e = _episode(k, LENGTHS[k])
        np.testing.assert_array_equal(d.t, e["t"].astype(np.float64))
        np.testing.assert_array_equal(d.wrench, e["wrench"].astype(np.float64))
        assert d.channel_names == ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
        assert d.metadata["episode_index"] == k
        assert d.metadata["tasks"] == ["insert the peg"]
        assert d.metadata["fps"] == 20.0


@needs_pyarrow
@pytest.mark.parametrize("writer", [write_lerobot_v21, write_lerobot_v30])
def test_lerobot_reads_every_episode_value_by_value(tmp_path, writer):
    root = writer(tmp_path / "ds")
    lib = DemonstrationLibrary.from_lerobot(
        root, wrench="observation.wrench", joints="observation.state", params=["depth"]
    )
    _check_lerobot_library(lib, "joint")
    version = "v3.0" if writer is write_lerobot_v30 else "v2.1"
    assert lib[0].metadata["codebase_version"] == version
    for k, d in enumerate(lib):
        np.testing.assert_array_equal(d.motion, _episode(k, LENGTHS[k])["joints"])
    cart = DemonstrationLibrary.from_lerobot(
        root, wrench="observation.wrench", pose="observation.pose", params=["depth"]
    )
    _check_lerobot_library(cart, "cartesian")
    for k, d in enumerate(cart):
        pose = _episode(k, LENGTHS[k])["pose"].astype(np.float64)
        np.testing.assert_array_equal(d.positions, pose[:, :3])
        np.testing.assert_allclose(d.quaternions, pose[:, 3:], rtol=0, atol=1e-7)
    # a subset of episodes, time from frame_index / fps, parameters from a table
    sub = DemonstrationLibrary.from_lerobot(
        root,
        wrench="observation.wrench",
        episodes=[2, 0],
        time=None,
        params={0: {"depth": 1.0}, 2: {"depth": 3.0}},
    )
    assert [d.metadata["episode_index"] for d in sub] == [2, 0]
    np.testing.assert_array_equal(sub.params_array()[:, 0], [3.0, 1.0])
    np.testing.assert_array_equal(sub[0].t, np.arange(LENGTHS[2]) / 20.0)
    assert sub.kind == "joint" and sub[0].motion.shape == (LENGTHS[2], 0)


@needs_pyarrow
def test_lerobot_units_and_joined_features(tmp_path):
    root = write_lerobot_v30(tmp_path / "ds")
    lib = DemonstrationLibrary.from_lerobot(
        root,
        wrench=["observation.wrench"],
        joints=["observation.state"],
        units={"angle": "deg", "force": "kN", "torque": "N·mm", "time": "ms"},
    )
    e = _episode(1, LENGTHS[1])
    w = e["wrench"].astype(np.float64)
    np.testing.assert_allclose(lib[1].wrench[:, :3], w[:, :3] * 1e3, rtol=1e-15)
    np.testing.assert_allclose(lib[1].wrench[:, 3:], w[:, 3:] * 1e-3, rtol=1e-15)
    np.testing.assert_allclose(
        lib[1].motion, e["joints"].astype(np.float64) * np.pi / 180, rtol=1e-15
    )
    np.testing.assert_allclose(lib[1].t, e["t"].astype(np.float64) * 1e-3, rtol=1e-15)
    assert lib[1].metadata["source_units"]["force"] == "kN"
    with pytest.raises(ValueError, match=r"units\['force'\]: unit mismatch: 'mm' is a length"):
        DemonstrationLibrary.from_lerobot(root, wrench="observation.wrench", units={"force": "mm"})
    with pytest.raises(ValueError, match=r"units: unknown quantity 'speed'"):
        DemonstrationLibrary.from_lerobot(root, wrench="observation.wrench", units={"speed": "m"})


@needs_pyarrow
def test_lerobot_broken_datasets_name_file_and_field(tmp_path):
    root = write_lerobot_v21(tmp_path / "ds")
    info = root / "meta" / "info.json"
    with pytest.raises(FileFormatError, match=r"info\.json'.*wrench: no feature 'observation\.ft'"):
        DemonstrationLibrary.from_lerobot(root, wrench="observation.ft")
    with pytest.raises(FileFormatError, match=r"feature 'observation\.image' has dtype 'video'"):
        DemonstrationLibrary.from_lerobot(root, wrench="observation.image")
    with pytest.raises(
        FileFormatError, match=r"episode 0: no task parameter\(s\) \['mass'\] in the episode's"
    ):
        DemonstrationLibrary.from_lerobot(root, wrench="observation.wrench", params=["mass"])
    with pytest.raises(ValueError, match=r"^episodes: \[7\] not in the dataset"):
        DemonstrationLibrary.from_lerobot(root, wrench="observation.wrench", episodes=[7])
    # a wrench of the wrong width: info.json says 6, the frames hold 5
    bad = _frames([1], 0)
    short = pa.array([r[:5] for r in bad.column("observation.wrench").to_pylist()])
    bad = bad.set_column(0, "observation.wrench", short)
    pq.write_table(bad, root / "data/chunk-000/episode_000001.parquet")
    with pytest.raises(
        FileFormatError,
        match=r"episode_000001\.parquet' episode 1: feature 'observation\.wrench': expected 6 "
        r"values per frame \(info\.json shape\), got 5 in frame 0",
    ):
        DemonstrationLibrary.from_lerobot(root, wrench="observation.wrench")
    # a NaN, and time going back, in episode 2
    table = _frames([2], 0)
    rows = table.column("observation.wrench").to_pylist()
    rows[2][4] = float("nan")
    pq.write_table(
        table.set_column(0, "observation.wrench", pa.array(rows, pa.list_(pa.float32(), 6))),
        root / "data/chunk-000/episode_000002.parquet",
    )
    with pytest.raises(
        FileFormatError,
        match=r"episode 2: wrench 'observation\.wrench': expected finite values, got nan in "
        r"sample 2",
    ):
        DemonstrationLibrary.from_lerobot(root, wrench="observation.wrench", episodes=[2])
    t = table.column("timestamp").to_pylist()
    t[3] = t[1]
    pq.write_table(
        table.set_column(3, "timestamp", pa.array(t, pa.float32())),
        root / "data/chunk-000/episode_000002.parquet",
    )
    with pytest.raises(
        FileFormatError, match=r"episode 2: timestamp: time must be strictly increasing; sample 3"
    ):
        DemonstrationLibrary.from_lerobot(root, wrench="observation.wrench", episodes=[2])
    # info.json: a missing field, an unknown layout
    meta = json.loads(info.read_text())
    del meta["fps"]
    info.write_text(json.dumps(meta))
    with pytest.raises(FileFormatError, match=r"info\.json'.*field 'fps'"):
        DemonstrationLibrary.from_lerobot(root, wrench="observation.wrench")
    info.write_text(json.dumps(_info("v1.6")))
    with pytest.raises(FileFormatError, match=r"field 'codebase_version': expected 'v2\.0'"):
        DemonstrationLibrary.from_lerobot(root, wrench="observation.wrench")
    with pytest.raises(FileNotFoundError, match=r"^root: .*not a folder"):
        DemonstrationLibrary.from_lerobot(tmp_path / "none", wrench="observation.wrench")


@needs_pyarrow
def test_lerobot_v30_checks_the_episode_length_and_bounds_the_bytes(tmp_path):
    root = write_lerobot_v30(tmp_path / "ds")
    info_size = (root / "meta/info.json").stat().st_size
    with pytest.raises(FileFormatError, match=r"info\.json' is too large to load: \d+ bytes"):
        DemonstrationLibrary.from_lerobot(root, wrench="observation.wrench", max_bytes=100)
    with pytest.raises(
        FileFormatError, match=r"file-000\.parquet': the episode metadata is too large to load"
    ):
        DemonstrationLibrary.from_lerobot(
            root, wrench="observation.wrench", max_bytes=info_size + 10
        )
    v2 = write_lerobot_v21(tmp_path / "v2")
    small = sum((v2 / "meta" / f).stat().st_size for f in ("info.json", "episodes.jsonl"))
    with pytest.raises(
        FileFormatError, match=r"episode_000000\.parquet': the columns read are too large"
    ):
        DemonstrationLibrary.from_lerobot(v2, wrench="observation.wrench", max_bytes=small + 10)
    lib = DemonstrationLibrary.from_lerobot(v2, wrench="observation.wrench", max_bytes=small + 4000)
    assert len(lib) == 3
    table = pq.read_table(root / "meta/episodes/chunk-000/file-000.parquet")
    lengths = pa.array([5, 8, 4], pa.int64())
    pq.write_table(
        table.set_column(2, "length", lengths), root / "meta/episodes/chunk-000/file-000.parquet"
    )
    with pytest.raises(
        FileFormatError,
        match=r"file-000\.parquet' episode 1: the episode metadata says length 8, the file has 7",
    ):
        DemonstrationLibrary.from_lerobot(root, wrench="observation.wrench")


# ----------------------------------------------------------------------------- robomimic


ROBO_LENGTHS = (6, 9, 5)


def write_robomimic(path, *, control_freq=20):
    """A robomimic-layout file: data/demo_{0,1,2} (robosuite's xyzw quaternions), a mask."""
    with h5py.File(path, "w") as f:
        data = f.create_group("data")
        data.attrs["total"] = sum(ROBO_LENGTHS)
        env = {"env_name": "Lift", "type": 1, "env_kwargs": {"control_freq": control_freq}}
        data.attrs["env_args"] = json.dumps(env)
        for k, n in enumerate(ROBO_LENGTHS):
            e = _episode(k, n)
            g = data.create_group(f"demo_{k}")
            g.attrs["num_samples"] = n
            g.attrs["depth"] = DEPTHS[k]
            g.attrs["model_file"] = "<mujoco/>"
            g.create_dataset("actions", data=np.zeros((n, 7)))
            obs = g.create_group("obs")
            obs.create_dataset("robot0_eef_pos", data=e["pose"][:, :3].astype(np.float64))
            xyzw = e["pose"][:, [4, 5, 6, 3]].astype(np.float64)
            obs.create_dataset("robot0_eef_quat", data=xyzw)
            obs.create_dataset("robot0_joint_pos", data=e["joints"].astype(np.float64))
            obs.create_dataset("ft", data=e["wrench"].astype(np.float64))
            obs.create_dataset("force", data=e["wrench"][:, :3].astype(np.float64))
            obs.create_dataset("torque", data=e["wrench"][:, 3:].astype(np.float64))
            obs.create_dataset("image", data=np.zeros((n, 4, 4, 3), np.uint8))
        mask = f.create_group("mask")
        mask.create_dataset("train", data=np.array([b"demo_0", b"demo_2"]))
        mask.create_dataset("valid", data=np.array([b"demo_1"]))
    return path


@needs_h5py
def test_robomimic_reads_every_demo_value_by_value(tmp_path):
    path = write_robomimic(tmp_path / "lift.hdf5")
    lib = DemonstrationLibrary.from_robomimic(
        path,
        wrench="obs/ft",
        pose=["obs/robot0_eef_pos", "obs/robot0_eef_quat"],
        quaternion="xyzw",
        params=["depth"],
    )
    assert len(lib) == 3 and lib.kind == "cartesian" and lib.param_names == ("depth",)
    np.testing.assert_array_equal(lib.params_array()[:, 0], DEPTHS)
    for k, d in enumerate(lib):
        e = _episode(k, ROBO_LENGTHS[k])
        np.testing.assert_array_equal(d.t, np.arange(ROBO_LENGTHS[k]) / 20.0)
        np.testing.assert_array_equal(d.wrench, e["wrench"].astype(np.float64))
        np.testing.assert_array_equal(d.positions, e["pose"][:, :3].astype(np.float64))
        np.testing.assert_allclose(d.quaternions, e["pose"][:, 3:], rtol=0, atol=1e-7)
        assert d.metadata == {
            "source": "robomimic",
            "demo": f"demo_{k}",
            "sample_rate_hz": 20.0,
            "env_name": "Lift",
        }
    # joints, a split, a wrench joined from force and torque, an explicit rate, units
    train = DemonstrationLibrary.from_robomimic(
        path,
        wrench=["obs/force", "obs/torque"],
        joints="obs/robot0_joint_pos",
        filter_key="train",
        rate=50,
        params={"demo_0": {"depth": 1.0}, "demo_2": {"depth": 2.0}},
        units={"force": "kN"},
    )
    assert [d.metadata["demo"] for d in train] == ["demo_0", "demo_2"]
    e = _episode(2, ROBO_LENGTHS[2])
    np.testing.assert_allclose(train[1].wrench[:, :3], e["wrench"][:, :3] * 1e3, rtol=1e-7)
    np.testing.assert_array_equal(train[1].wrench[:, 3:], e["wrench"][:, 3:])
    np.testing.assert_array_equal(train[1].motion, e["joints"].astype(np.float64))
    np.testing.assert_array_equal(train[1].t, np.arange(ROBO_LENGTHS[2]) / 50.0)
    np.testing.assert_array_equal(train.params_array()[:, 0], [1.0, 2.0])


@needs_h5py
def test_robomimic_broken_files_name_demo_and_key(tmp_path):
    path = write_robomimic(tmp_path / "lift.hdf5")
    with pytest.raises(
        FileFormatError, match=r"lift\.hdf5' demo_0: no dataset 'obs/wrench' .*'obs/ft'"
    ):
        DemonstrationLibrary.from_robomimic(path, wrench="obs/wrench")
    with pytest.raises(
        FileFormatError,
        match=r"demo_0: 'obs/image': expected a \(T, k\) array .*shape \(6, 4, 4, 3\)",
    ):
        DemonstrationLibrary.from_robomimic(path, wrench="obs/image")
    with pytest.raises(
        FileFormatError,
        match=r"demo_0: pose 'obs/robot0_eef_pos': expected 7 columns \[x, y, z, qw, qx, qy, "
        r"qz\], got shape \(6, 3\)",
    ):
        DemonstrationLibrary.from_robomimic(path, wrench="obs/ft", pose="obs/robot0_eef_pos")
    with pytest.raises(FileFormatError, match=r"no filter key 'mask/test'.*\['train', 'valid'\]"):
        DemonstrationLibrary.from_robomimic(path, wrench="obs/ft", filter_key="test")
    with pytest.raises(FileFormatError, match=r"demo_0: no task parameter\(s\) \['mass'\]"):
        DemonstrationLibrary.from_robomimic(path, wrench="obs/ft", params=["mass"])
    with pytest.raises(FileFormatError, match=r"too large to load: more than max_bytes=64"):
        DemonstrationLibrary.from_robomimic(path, wrench="obs/ft", max_bytes=64)
    # the quaternions in asm's order are read from robosuite's: a norm check catches it
    with pytest.raises(
        FileFormatError, match=r"demo_0: pose .*expected unit quaternions in columns 3\.\.6"
    ):
        DemonstrationLibrary.from_robomimic(
            path, wrench="obs/ft", pose=["obs/robot0_eef_quat", "obs/robot0_eef_pos"]
        )
    with h5py.File(path, "a") as f:
        f["data/demo_1/obs/ft"][3, 2] = np.nan
        f["data/demo_2"].attrs["num_samples"] = 99
        f["data/demo_0/obs/robot0_joint_pos"].attrs["units"] = "deg"
        del f["data"].attrs["env_args"]
    with pytest.raises(FileFormatError, match=r"no sample rate: .*pass rate="):
        DemonstrationLibrary.from_robomimic(path, wrench="obs/ft")
    with pytest.raises(
        FileFormatError,
        match=r"demo_1: wrench 'obs/ft': expected finite values, got nan in sample 3",
    ):
        DemonstrationLibrary.from_robomimic(path, wrench="obs/ft", demos=["demo_1"], rate=20)
    with pytest.raises(FileFormatError, match=r"demo_2: attribute num_samples is 99, the datasets"):
        DemonstrationLibrary.from_robomimic(path, wrench="obs/ft", demos=["demo_2"], rate=20)
    # a unit mismatch: the file declares degrees, the caller did not say so
    with pytest.raises(
        FileFormatError,
        match=r"demo_0: 'obs/robot0_joint_pos': unit mismatch: the file declares units 'deg'; "
        r"expected 'rad'",
    ):
        DemonstrationLibrary.from_robomimic(
            path, wrench="obs/ft", joints="obs/robot0_joint_pos", demos=["demo_0"], rate=20
        )
    lib = DemonstrationLibrary.from_robomimic(
        path,
        wrench="obs/ft",
        joints="obs/robot0_joint_pos",
        demos=["demo_0"],
        rate=20,
        units={"angle": "deg"},
    )
    e = _episode(0, ROBO_LENGTHS[0])
    np.testing.assert_allclose(lib[0].motion, np.deg2rad(e["joints"].astype(np.float64)))
    (tmp_path / "text.hdf5").write_text("not hdf5")
    with pytest.raises(FileFormatError, match=r"text\.hdf5' is damaged or not an HDF5 file"):
        DemonstrationLibrary.from_robomimic(tmp_path / "text.hdf5", wrench="obs/ft")


# ----------------------------------------------------------------------------- MATLAB


MAT_LENGTHS = (8, 11)


def _trial(k):
    e = _episode(k, MAT_LENGTHS[k])
    return {
        "time": e["t"].astype(np.float64)[:, None],  # a column vector, as MATLAB saves it
        "ft": e["wrench"].astype(np.float64),
        "q": np.rad2deg(e["joints"].astype(np.float64)),
        "depth": DEPTHS[k],
    }


def test_mat_one_recording_value_by_value(tmp_path):
    tr = _trial(0)
    path = tmp_path / "wipe.mat"
    sio.savemat(
        path,
        {"time": tr["time"].T, "ft": tr["ft"], "q": tr["q"], "depth": 0.11, "run": {"F": tr["ft"]}},
    )
    d = Demonstration.from_mat(
        path, t="time", wrench="ft", joints="q", params=["depth"], units={"angle": "deg"}
    )
    e = _episode(0, MAT_LENGTHS[0])
    np.testing.assert_array_equal(d.t, e["t"].astype(np.float64))
    np.testing.assert_array_equal(d.wrench, e["wrench"].astype(np.float64))
    np.testing.assert_allclose(d.motion, e["joints"].astype(np.float64), rtol=1e-15, atol=1e-15)
    assert d.params == {"depth": 0.11}
    assert d.metadata == {"source": "mat", "source_units": {"angle": "deg"}}
    # a struct field by its dotted path, a fixed rate, parameters given
    r = Demonstration.from_mat(path, rate=100, wrench="run.F", params={"depth": 0.2})
    np.testing.assert_array_equal(r.wrench, e["wrench"].astype(np.float64))
    np.testing.assert_array_equal(r.t, np.arange(MAT_LENGTHS[0]) / 100.0)
    assert r.metadata["sample_rate_hz"] == 100.0 and r.params == {"depth": 0.2}


@pytest.mark.parametrize("container", ["struct", "cell"])
def test_mat_library_of_trials(tmp_path, container):
    trials = [_trial(0), _trial(1)]
    if container == "struct":
        arr = np.zeros((1, 2), dtype=[(k, "O") for k in trials[0]])
        for i, tr in enumerate(trials):
            for k, v in tr.items():
                arr[0, i][k] = v
    else:
        arr = np.empty((1, 2), dtype=object)
        for i, tr in enumerate(trials):
            arr[0, i] = tr
    path = tmp_path / "trials.mat"
    sio.savemat(path, {"trials": arr})
    lib = DemonstrationLibrary.from_mat(
        path, trials="trials", t="time", wrench="ft", joints="q", params=["depth"],
        units={"angle": "deg"},
    )  # fmt: skip
    assert len(lib) == 2 and lib.param_names == ("depth",)
    np.testing.assert_array_equal(lib.params_array()[:, 0], DEPTHS[:2])
    for k, d in enumerate(lib):
        e = _episode(k, MAT_LENGTHS[k])
        np.testing.assert_array_equal(d.t, e["t"].astype(np.float64))
        np.testing.assert_array_equal(d.wrench, e["wrench"].astype(np.float64))
        np.testing.assert_allclose(d.motion, e["joints"].astype(np.float64), atol=1e-15)
        assert d.metadata["trial"] == k + 1


def test_mat_broken_files_name_the_variable(tmp_path):
    tr = _trial(1)
    path = tmp_path / "bad.mat"
    t = tr["time"][:, 0].copy()
    t[4] = t[2]
    nan = tr["ft"].copy()
    nan[5, 1] = np.nan
    sio.savemat(path, {"time": tr["time"], "back": t, "ft": tr["ft"], "ftT": tr["ft"].T})
    sio.savemat(tmp_path / "nan.mat", {"time": tr["time"], "ft": nan})
    with pytest.raises(FileFormatError, match=r"bad\.mat': no variable 'force'; the file has"):
        Demonstration.from_mat(path, t="time", wrench="force")
    with pytest.raises(
        FileFormatError,
        match=r"wrench 'ftT': shape \(6, 11\) holds the 11 samples in columns",
    ):
        Demonstration.from_mat(path, t="time", wrench="ftT")
    with pytest.raises(
        FileFormatError, match=r"'back': time must be strictly increasing; sample 4"
    ):
        Demonstration.from_mat(path, t="back", wrench="ft")
    with pytest.raises(
        FileFormatError,
        match=r"nan\.mat': wrench 'ft': expected finite values, got nan in sample 5",
    ):
        Demonstration.from_mat(tmp_path / "nan.mat", t="time", wrench="ft")
    with pytest.raises(FileFormatError, match=r"'ft\.x': 'ft' is not a struct"):
        Demonstration.from_mat(path, t="time", wrench="ft.x")
    with pytest.raises(ValueError, match=r"^t, rate: give one"):
        Demonstration.from_mat(path, wrench="ft")
    with pytest.raises(ValueError, match=r"units\['torque'\]: unit mismatch: 'ms' is a time"):
        Demonstration.from_mat(path, t="time", wrench="ft", units={"torque": "ms"})
    with pytest.raises(FileFormatError, match=r"too large to load: \d+ bytes, more than max_b"):
        Demonstration.from_mat(path, t="time", wrench="ft", max_bytes=100)
    with pytest.raises(FileFormatError, match=r"bad\.mat': no variable 'trials'"):
        DemonstrationLibrary.from_mat(path, trials="trials", t="time", wrench="ft")
    with pytest.raises(FileFormatError, match=r"'time': expected a struct array or a cell array"):
        DemonstrationLibrary.from_mat(path, trials="time", t="time", wrench="ft")


def _write_mat73(path, variables):
    """A MATLAB v7.3 file as MATLAB writes it: a 512-byte header block, then HDF5.

    Arrays are stored transposed (MATLAB is column-major) with a MATLAB_class attribute;
    a struct is a group; a struct array keeps, per field, a dataset of object references
    into the group '#refs#'.
    """
    with h5py.File(path, "w", userblock_size=512) as f:
        refs = f.create_group("#refs#")

        def put(group, name, value):
            if isinstance(value, dict):
                g = group.create_group(name)
                g.attrs["MATLAB_class"] = np.bytes_("struct")
                for k, v in value.items():
                    put(g, k, v)
            elif isinstance(value, list):  # a 1xN struct array
                g = group.create_group(name)
                g.attrs["MATLAB_class"] = np.bytes_("struct")
                for field in value[0]:
                    ids = []
                    for i, element in enumerate(value):
                        key = f"{name}_{field}_{i}"
                        put(refs, key, element[field])
                        ids.append(refs[key].ref)
                    g.create_dataset(field, data=np.array(ids, dtype=h5py.ref_dtype)[:, None])
            else:
                ds = group.create_dataset(name, data=np.atleast_2d(np.asarray(value, float)).T)
                ds.attrs["MATLAB_class"] = np.bytes_("double")

        for name, value in variables.items():
            put(f, name, value)
    header = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: synthetic HDF5 schema 1.00 ."
    with open(path, "r+b") as fh:
        fh.write(header.ljust(116) + b"\x00" * 8 + b"\x00\x02IM")


@needs_h5py
def test_mat_v73_files_read_through_h5py(tmp_path):
    trials = [_trial(0), _trial(1)]
    path = tmp_path / "v73.mat"
    _write_mat73(path, {"time": trials[0]["time"], "ft": trials[0]["ft"], "trials": trials})
    with pytest.raises(NotImplementedError):
        sio.loadmat(path)  # scipy itself does not read v7.3: the reader goes through h5py
    d = Demonstration.from_mat(path, t="time", wrench="ft")
    e = _episode(0, MAT_LENGTHS[0])
    np.testing.assert_array_equal(d.t, e["t"].astype(np.float64))
    np.testing.assert_array_equal(d.wrench, e["wrench"].astype(np.float64))
    lib = DemonstrationLibrary.from_mat(
        path, trials="trials", t="time", wrench="ft", joints="q", params=["depth"],
        units={"angle": "deg"},
    )  # fmt: skip
    assert len(lib) == 2
    np.testing.assert_array_equal(lib.params_array()[:, 0], DEPTHS[:2])
    for k, rec in enumerate(lib):
        e = _episode(k, MAT_LENGTHS[k])
        np.testing.assert_array_equal(rec.wrench, e["wrench"].astype(np.float64))
        np.testing.assert_allclose(rec.motion, e["joints"].astype(np.float64), atol=1e-15)
    with pytest.raises(FileFormatError, match=r"v73\.mat': no variable 'F'; the file has"):
        Demonstration.from_mat(path, t="time", wrench="F")
    # a compressed variable declares more bytes than the file holds: bounded before reading
    big = tmp_path / "big73.mat"
    _write_mat73(big, {"time": np.arange(40000.0)})
    with h5py.File(big, "a") as f:
        ds = f.create_dataset("ft", data=np.zeros((6, 40000)), compression="gzip")
        ds.attrs["MATLAB_class"] = np.bytes_("double")
    size = big.stat().st_size
    assert size < 40000 * 8 + 40000 * 6 * 8
    with pytest.raises(
        FileFormatError,
        match=r"variables read are too large to load: more than max_bytes=\d+ "
        r"bytes at 'ft'",
    ):
        Demonstration.from_mat(big, t="time", wrench="ft", max_bytes=max(size, 40000 * 8) + 100)
    v5 = tmp_path / "big5.mat"
    sio.savemat(v5, {"ft": np.zeros((40000, 6))}, do_compression=True)
    assert v5.stat().st_size < 100_000
    with pytest.raises(FileFormatError, match=r"variables read are too large.*at 'ft'"):
        Demonstration.from_mat(v5, rate=10, wrench="ft", max_bytes=100_000)


# ----------------------------------------------------------------------------- asm import


def _run_import(argv):
    """Parse ``asm import ...`` with the subcommand alone and run it (as sim.cli.main does)."""
    from sim.cli.import_files import add_import
    from sim.cli.options import Parser

    parser = Parser(prog="asm")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    add_import(sub)
    args = parser.parse_args(["import", *map(str, argv)])
    return args.func(args)


@needs_pyarrow
@needs_h5py
def test_cli_import_every_format(tmp_path, capsys):
    # CSV without a time column, at a fixed rate, its column renamed
    _write_csv(tmp_path / "board.csv", ["f"], [[1.0], [2.0], [4.0]])
    out = tmp_path / "csv.npz"
    args = [tmp_path / "board.csv", "--format", "csv", "--out", out, "--rate", "20"]
    assert _run_import([*args, "--column", "f=Fz", "--param", "depth=0.1"]) == 0
    assert "wrote" in capsys.readouterr().out
    lib = DemonstrationLibrary.load(out)
    np.testing.assert_array_equal(lib[0].t, [0.0, 0.05, 0.1])
    np.testing.assert_array_equal(lib[0].wrench[:, 0], [1.0, 2.0, 4.0])
    assert lib[0].params == {"depth": 0.1} and lib.channel_names == ("Fz",)
    # LeRobot v3.0, the parameters from the episode metadata
    root = write_lerobot_v30(tmp_path / "ds")
    out = tmp_path / "lerobot.npz"
    argv = [root, "--format", "lerobot", "--out", out, "--wrench", "observation.wrench"]
    assert _run_import([*argv, "--joints", "observation.state", "--param-from", "depth"]) == 0
    lib = DemonstrationLibrary.load(out)
    assert len(lib) == 3
    np.testing.assert_array_equal(lib.params_array()[:, 0], DEPTHS)
    np.testing.assert_array_equal(lib[2].wrench, _episode(2, LENGTHS[2])["wrench"])
    # robomimic, a split, robosuite's quaternion order, parameters from a table
    path = write_robomimic(tmp_path / "lift.hdf5")
    table = _write_csv(tmp_path / "p.csv", ["demo", "depth"], [["demo_0", 0.5], ["demo_2", 0.7]])
    out = tmp_path / "robomimic.npz"
    argv = [path, "--format", "robomimic", "--out", out, "--wrench", "obs/ft"]
    argv += ["--pose", "obs/robot0_eef_pos", "--pose", "obs/robot0_eef_quat"]
    argv += ["--quaternion", "xyzw", "--filter-key", "train", "--params-csv", table]
    assert _run_import(argv) == 0
    lib = DemonstrationLibrary.load(out)
    assert lib.kind == "cartesian" and [d.metadata["demo"] for d in lib] == ["demo_0", "demo_2"]
    np.testing.assert_array_equal(lib.params_array()[:, 0], [0.5, 0.7])
    np.testing.assert_array_equal(lib[1].positions, _episode(2, 5)["pose"][:, :3])
    # .mat, a struct array of trials, degrees converted
    trials = [_trial(0), _trial(1)]
    arr = np.zeros((1, 2), dtype=[(k, "O") for k in trials[0]])
    for i, tr in enumerate(trials):
        for k, v in tr.items():
            arr[0, i][k] = v
    sio.savemat(tmp_path / "wipe.mat", {"trials": arr})
    out = tmp_path / "mat.npz"
    capsys.readouterr()
    argv = [tmp_path / "wipe.mat", "--format", "mat", "--out", out, "--trials", "trials"]
    argv += ["--time", "time", "--wrench", "ft", "--joints", "q", "--unit", "angle=deg"]
    assert _run_import([*argv, "--param-from", "depth", "--quiet"]) == 0
    assert capsys.readouterr().out == ""
    lib = DemonstrationLibrary.load(out)
    np.testing.assert_allclose(lib[1].motion, _episode(1, MAT_LENGTHS[1])["joints"], atol=1e-7)
    np.testing.assert_array_equal(lib.params_array()[:, 0], DEPTHS[:2])


@needs_pyarrow
def test_cli_import_errors_are_one_line_naming_the_option(tmp_path):
    from sim.cli.options import CLIError

    root = write_lerobot_v21(tmp_path / "ds")
    out = tmp_path / "lib.npz"
    base = [root, "--format", "lerobot", "--out", out]

    def error(argv):
        with pytest.raises(CLIError) as info:
            _run_import(argv)
        text = str(info.value)
        assert "\n" not in text
        return text

    assert error([*base]).startswith("--wrench: required")
    text = error([*base, "--wrench", "observation.ft"])
    assert text.startswith("FILE_OR_FOLDER: ") and "no feature 'observation.ft'" in text
    text = error([*base, "--wrench", "observation.wrench", "--unit", "force=mm"])
    assert text.startswith("--unit (units['force']): unit mismatch: 'mm' is a length unit")
    text = error([*base, "--wrench", "observation.wrench", "--param-from", "mass"])
    assert "episode 0: no task parameter(s) ['mass']" in text
    assert error([root, "--format", "lerobot", "--out", tmp_path / "x.txt"]).startswith(
        "--out: expected a .npz file name"
    )
    assert error([tmp_path / "none", "--format", "csv", "--out", out]).startswith(
        "FILE_OR_FOLDER: no such file or folder"
    )
    assert error([*base, "--wrench", "observation.wrench", "--column", "a=b"]).startswith(
        "--column/--ignore/--channels: options of --format csv only"
    )
    assert not out.exists()  # nothing written on an error
    # a bad value of an option: argparse's one line, exit code 2
    with pytest.raises(SystemExit) as exit_info:
        _run_import([*base, "--rate", "-3"])
    assert exit_info.value.code == 2


def test_readers_without_their_extra_name_it(tmp_path, monkeypatch):
    import sys

    from sim.cli.options import CLIError

    for name in ("pyarrow", "pyarrow.parquet", "pyarrow.compute", "h5py"):
        monkeypatch.setitem(sys.modules, name, None)  # import raises ImportError
    (tmp_path / "ds").mkdir()
    with pytest.raises(ImportError, match=r"needs pyarrow, the 'lerobot' extra: pip install"):
        DemonstrationLibrary.from_lerobot(tmp_path / "ds", wrench="observation.wrench")
    (tmp_path / "x.hdf5").write_bytes(b"\x89HDF\r\n\x1a\n")
    with pytest.raises(ImportError, match=r"from_robomimic needs h5py, the 'hdf5' extra"):
        DemonstrationLibrary.from_robomimic(tmp_path / "x.hdf5", wrench="obs/ft")
    (tmp_path / "v73.mat").write_bytes(b"MATLAB 7.3 MAT-file".ljust(600, b" "))
    with pytest.raises(ImportError, match=r"MATLAB v7\.3 \.mat file needs h5py, the 'hdf5' extra"):
        Demonstration.from_mat(tmp_path / "v73.mat", rate=10, wrench="ft")
    with pytest.raises(CLIError, match=r"^--format lerobot: reading LeRobot datasets needs"):
        _run_import([tmp_path / "ds", "--format", "lerobot", "--out", tmp_path / "o.npz",
                     "--wrench", "w"])  # fmt: skip


@needs_pyarrow
def test_lerobot_channel_names_from_the_feature_names(tmp_path):
    root = write_lerobot_v21(tmp_path / "ds")
    with pytest.raises(
        FileFormatError, match=r"wrench 'observation\.pose': expected 6 columns .* channel_names"
    ):
        DemonstrationLibrary.from_lerobot(root, wrench="observation.pose")
    info = json.loads((root / "meta/info.json").read_text())
    info["features"]["observation.pose"]["names"] = {"axes": list("abcdefg")}
    (root / "meta/info.json").write_text(json.dumps(info))
    lib = DemonstrationLibrary.from_lerobot(root, wrench="observation.pose")
    assert lib.channel_names == tuple("abcdefg")
    np.testing.assert_array_equal(lib[1].wrench, _episode(1, LENGTHS[1])["pose"])
    given = DemonstrationLibrary.from_lerobot(
        root, wrench="observation.pose", channel_names=list("ABCDEFG")
    )
    assert given.channel_names == tuple("ABCDEFG")
