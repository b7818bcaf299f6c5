"""Poses given as position + roll/pitch/yaw, read into asm's quaternions, scipy as the peer.

The convention is ROS's (extrinsic x-y-z, R = Rz(yaw) Ry(pitch) Rx(roll)), which scipy
spells ``Rotation.from_euler("xyz", ...)``; every reader (CSV, MATLAB, robomimic HDF5) gives
the orientation scipy gives, in degrees too when the units say so.
"""

import importlib.util

import numpy as np
import pytest
import scipy.io
from scipy.spatial.transform import Rotation

from asm.data import Demonstration, DemonstrationLibrary
from asm.data._orientation import rpy_to_quaternion
from asm.persistence import FileFormatError
from asm.quaternion import qmatrix

needs_h5py = pytest.mark.skipif(
    importlib.util.find_spec("h5py") is None, reason="the optional extra 'hdf5' (h5py)"
)
T = 40


def angles(n=T, seed=0):
    """Roll, yaw over the full circle, pitch within (-pi/2, pi/2), and the gimbal edges."""
    rng = np.random.default_rng(seed)
    a = np.column_stack(
        [rng.uniform(-np.pi, np.pi, n), rng.uniform(-1.5, 1.5, n), rng.uniform(-np.pi, np.pi, n)]
    )
    a[:3, 1] = [np.pi / 2, -np.pi / 2, 0.0]  # pitch at the gimbal lock, and none
    return a


def peer(rpy):
    """scipy's quaternions in asm's order (w, x, y, z)."""
    return Rotation.from_euler("xyz", rpy).as_quat()[:, [3, 0, 1, 2]]


def matrices(q):
    return np.stack([qmatrix(row) for row in q])


def assert_same_orientation(q, rpy):
    """Same rotations: |<q, q_scipy>| = 1 (q and -q are one orientation), same matrices."""
    np.testing.assert_allclose(np.abs(np.sum(q * peer(rpy), axis=1)), 1.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(matrices(q), Rotation.from_euler("xyz", rpy).as_matrix(), atol=1e-12)


def test_the_conversion_is_scipys_extrinsic_xyz():
    rpy = angles(500)
    q = rpy_to_quaternion(rpy)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, rtol=0, atol=1e-15)
    assert np.all(q[:, 0] >= 0)
    ref = peer(rpy) * np.where(peer(rpy)[:, :1] < 0, -1.0, 1.0)
    np.testing.assert_allclose(q, ref, rtol=0, atol=1e-12)
    assert_same_orientation(q, rpy)
    # extrinsic x-y-z is intrinsic z-y'-x'' with the angles reversed: yaw, pitch, roll
    intrinsic = Rotation.from_euler("ZYX", rpy[:, ::-1]).as_matrix()
    np.testing.assert_allclose(matrices(q), intrinsic, atol=1e-12)
    # and it is not scipy's intrinsic "XYZ" (the other reading of "roll, pitch, yaw")
    assert not np.allclose(matrices(q), Rotation.from_euler("XYZ", rpy).as_matrix(), atol=1e-3)
    with pytest.raises(ValueError, match=r"^rpy: expected shape \(\.\.\., 3\)"):
        rpy_to_quaternion(np.zeros((4, 4)))


def test_csv_with_roll_pitch_yaw_in_degrees(tmp_path):
    rpy = angles()
    pos = np.random.default_rng(1).uniform(-0.5, 0.5, (T, 3))
    F = np.random.default_rng(2).normal(size=(T, 3))
    path = tmp_path / "rpy.csv"
    cols = ["time", "px", "py", "pz", "r", "p", "yw", "Fx", "Fy", "Fz"]
    body = np.column_stack([np.arange(T) * 0.01, pos * 1000.0, np.degrees(rpy), F])
    np.savetxt(path, body, delimiter=",", header=",".join(cols), comments="", fmt="%.17g")
    d = Demonstration.from_csv(
        path,
        columns={"px": "x", "py": "y", "pz": "z", "r": "roll", "p": "pitch", "yw": "yaw"},
        units={"px": "mm", "py": "mm", "pz": "mm", "r": "deg", "p": "deg", "yw": "deg"},
    )
    assert d.kind == "cartesian"
    np.testing.assert_allclose(d.positions, pos, rtol=0, atol=1e-15)
    assert_same_orientation(d.quaternions, rpy)
    np.testing.assert_array_equal(d.wrench, F)


def test_csv_orientation_errors_name_the_columns(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("t,x,y,z,roll,pitch\n0,0,0,0,0,0\n1,0,0,0,0,0\n")
    with pytest.raises(ValueError, match=r"lacks pose column\(s\) \['qw'.*or give the orient"):
        Demonstration.from_csv(path)
    path.write_text("t,x,y,z,roll,pitch,yaw,qw\n0,0,0,0,0,0,0,1\n1,0,0,0,0,0,0,1\n")
    with pytest.raises(ValueError, match=r"roll, pitch, yaw and only some of the quaternion"):
        Demonstration.from_csv(path)
    path.write_text("t,x,y,z,roll,pitch,yaw\n0,0,0,0,0,0,0\n1,0,0,0,0,0,0\n")
    with pytest.raises(ValueError, match=r"units\['roll'\] \(column 'roll'\).*mm"):
        Demonstration.from_csv(path, units={"roll": "mm"})  # a length unit for an angle


def test_mat_with_a_pose_of_roll_pitch_yaw(tmp_path):
    rpy = angles()
    pos = np.random.default_rng(3).uniform(-0.5, 0.5, (T, 3))
    path = tmp_path / "rpy.mat"
    scipy.io.savemat(path, {"t": np.arange(T) * 0.01, "pose": np.column_stack([pos, rpy])})
    d = Demonstration.from_mat(path, t="t", pose="pose", quaternion="rpy")
    np.testing.assert_array_equal(d.positions, pos)
    assert_same_orientation(d.quaternions, rpy)
    scipy.io.savemat(path, {"t": np.arange(T) * 0.01, "pose": np.column_stack([pos, rpy])[:, :5]})
    with pytest.raises(FileFormatError, match=r"expected 6 columns \[x, y, z, roll, pitch, yaw\]"):
        Demonstration.from_mat(path, t="t", pose="pose", quaternion="rpy")
    with pytest.raises(ValueError, match=r"^quaternion: expected 'wxyz'.*'rpy'"):
        Demonstration.from_mat(path, t="t", pose="pose", quaternion="zyx")


@needs_h5py
def test_robomimic_with_position_and_rpy_datasets_in_degrees(tmp_path):
    import h5py

    rpy = [angles(n, seed=k) for k, n in enumerate((12, 9))]
    path = tmp_path / "rpy.hdf5"
    with h5py.File(path, "w") as f:
        for k, a in enumerate(rpy):
            obs = f.create_group(f"data/demo_{k}/obs")
            obs.create_dataset("eef_pos", data=np.full((len(a), 3), 0.1 * k))
            obs.create_dataset("ft", data=np.ones((len(a), 6)))
            ds = obs.create_dataset("eef_rpy", data=np.degrees(a))
            ds.attrs["units"] = "deg"
    kw = {"wrench": "obs/ft", "pose": ["obs/eef_pos", "obs/eef_rpy"], "quaternion": "rpy"}
    kw["rate"] = 20.0
    lib = DemonstrationLibrary.from_robomimic(path, units={"angle": "deg"}, **kw)
    for d, a in zip(lib, rpy, strict=True):
        assert_same_orientation(d.quaternions, a)
    with pytest.raises(FileFormatError, match=r"'obs/eef_rpy'.*deg"):  # the file says deg
        DemonstrationLibrary.from_robomimic(path, **kw)
