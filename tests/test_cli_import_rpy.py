"""``asm import --quaternion rpy``: a pose of x, y, z, roll, pitch, yaw from the command line,
checked against scipy's extrinsic x-y-z rotation (the convention of asm.data._orientation)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.io as sio
from scipy.spatial.transform import Rotation

from asm.data import DemonstrationLibrary
from sim import cli


def test_a_mat_pose_in_roll_pitch_yaw_is_read_as_quaternions(tmp_path):
    rng = np.random.default_rng(4)
    n = 50
    rpy = rng.uniform(-np.pi, np.pi, (n, 3)) * np.array([1.0, 0.45, 1.0])
    xyz = rng.normal(size=(n, 3))
    wrench = rng.normal(size=(n, 6))
    path = tmp_path / "trial.mat"
    sio.savemat(path, {"t": np.arange(n) / 100.0, "ft": wrench, "pose": np.hstack([xyz, rpy])})
    out = tmp_path / "lib.npz"
    argv = ["import", str(path), "--format", "mat", "--time", "t", "--wrench", "ft"]
    argv += ["--pose", "pose", "--quaternion", "rpy", "--out", str(out), "--quiet"]
    assert cli.main(argv) == 0
    (demo,) = DemonstrationLibrary.load(out)
    xyzw = Rotation.from_euler("xyz", rpy).as_quat()
    want = np.hstack([xyzw[:, 3:], xyzw[:, :3]])
    got = demo.motion[:, 3:7]
    got = got * np.sign(np.sum(got * want, axis=1))[:, None]  # q and -q are one rotation
    np.testing.assert_allclose(demo.motion[:, :3], xyz, atol=1e-12)
    np.testing.assert_allclose(got, want, atol=1e-12)
    np.testing.assert_array_equal(demo.wrench, wrench)


def test_rpy_is_one_of_the_documented_choices(capsys):
    with pytest.raises(SystemExit):
        cli.build_parser().parse_args(["import", "x.mat", "--format", "mat", "--out", "o.npz",
                                       "--quaternion", "euler"])  # fmt: skip
    assert "'rpy'" in capsys.readouterr().err
