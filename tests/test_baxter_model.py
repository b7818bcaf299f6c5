"""The Baxter right-arm MJCF against the published URDF numbers and the equivalent DH table."""

import mujoco
import numpy as np
import pytest
from sim.models import model_path

from sim.robots.baxter import (
    BASE_HEIGHT,
    EFFORT_LIMITS,
    JOINT_LOWER,
    JOINT_NAMES,
    JOINT_UPPER,
    LINK_MASSES,
    URDF_JOINT_ORIGINS,
    BaxterKinematics,
    dls_ik,
    quat_to_yaw,
    yaw_down_quat,
)

# The numbers of Rethink Robotics' baxter_arm.urdf (models/README_baxter.md), typed in again
# here on purpose (independent of sim.robots.baxter): joint origins xyz, rpy of torso->mount,
# s0, s1, e0, e1, w0, w1, w2, hand.
PI = np.pi
ORIGINS = [
    ((0.024645, -0.219645, 0.118588), (0, 0, -PI / 4)),
    ((0.055695, 0, 0.011038), (0, 0, 0)),
    ((0.069, 0, 0.27035), (-PI / 2, 0, 0)),
    ((0.102, 0, 0), (PI / 2, 0, PI / 2)),
    ((0.069, 0, 0.26242), (-PI / 2, -PI / 2, 0)),
    ((0.10359, 0, 0), (PI / 2, 0, PI / 2)),
    ((0.01, 0, 0.2707), (-PI / 2, -PI / 2, 0)),
    ((0.115975, 0, 0), (PI / 2, 0, PI / 2)),
    ((0, 0, 0.11355), (0, 0, 0)),
]
LIMITS = [
    (-1.70168, 1.70168),
    (-2.147, 1.047),
    (-3.05418, 3.05418),
    (-0.05, 2.618),
    (-3.059, 3.059),
    (-1.5708, 2.094),
    (-3.059, 3.059),
]
EFFORTS = [50, 100, 50, 50, 15, 15, 15]
MASSES = [5.70044, 3.22698, 4.31272, 2.07206, 2.24665, 1.60979, 0.35093]
EE_OFFSET = 0.095  # right_ee site on the hand z axis (m), see baxter_arm.xml


def _rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx  # URDF: roll, pitch, yaw about fixed axes


def _T(xyz=(0, 0, 0), R=None):
    A = np.eye(4)
    A[:3, 3] = xyz
    if R is not None:
        A[:3, :3] = R
    return A


def urdf_fk(q):
    """URDF chain in numpy: frame of every joint (after its rotation) and of the hand."""
    A = _T((0, 0, BASE_HEIGHT)) @ _T(ORIGINS[0][0], _rpy(*ORIGINS[0][1]))
    frames = []
    for (xyz, rpy), qi in zip(ORIGINS[1:8], q, strict=True):
        A = A @ _T(xyz, _rpy(*rpy)) @ _T(R=_rpy(0, 0, qi))
        frames.append(A)
    hand = A @ _T(ORIGINS[8][0])
    return frames, hand


def dh_fk(q):
    """Equivalent standard DH of Ju et al. (2015), from the s0 joint frame to the hand."""
    d = [0.27035, 0, 0.36442, 0, 0.37429, 0, 0.2295]
    a = [0.069, 0, 0.069, 0, 0.010, 0, 0]
    alpha = [-PI / 2, PI / 2, -PI / 2, PI / 2, -PI / 2, PI / 2, 0]
    A = np.eye(4)
    for i in range(7):
        th = q[i] + (PI / 2 if i == 1 else 0.0)
        A = A @ _T(R=_rpy(0, 0, th)) @ _T((0, 0, d[i])) @ _T((a[i], 0, 0), _rpy(alpha[i], 0, 0))
    return A


@pytest.fixture(scope="module")
def arm():
    m = mujoco.MjModel.from_xml_path(str(model_path("baxter_arm.xml")))
    return m, mujoco.MjData(m)


def test_joint_names_axes_limits_efforts_masses(arm):
    m, _ = arm
    assert [m.joint(i).name for i in range(m.njnt)] == list(JOINT_NAMES)
    np.testing.assert_allclose(m.jnt_axis, np.tile([0, 0, 1], (7, 1)))
    np.testing.assert_allclose(m.jnt_range, LIMITS)
    np.testing.assert_allclose(m.jnt_actfrcrange, [(-e, e) for e in EFFORTS])
    assert m.jnt_actfrclimited.all()
    bodies = [
        "right_upper_shoulder",
        "right_lower_shoulder",
        "right_upper_elbow",
        "right_lower_elbow",
        "right_upper_forearm",
        "right_lower_forearm",
        "right_wrist",
    ]
    np.testing.assert_allclose([m.body(b).mass[0] for b in bodies], MASSES)
    # the hand: URDF 0.191 kg plus the (estimated) 0.3 kg electric gripper
    np.testing.assert_allclose(m.body("right_hand").mass[0], 0.191 + 0.3)
    # sim.robots.baxter's tables are the same numbers
    np.testing.assert_allclose(np.c_[JOINT_LOWER, JOINT_UPPER], LIMITS)
    np.testing.assert_allclose(EFFORT_LIMITS, EFFORTS)
    np.testing.assert_allclose(LINK_MASSES, [*MASSES, 0.191])
    for (xyz, rpy), (xyz2, rpy2) in zip(ORIGINS, URDF_JOINT_ORIGINS, strict=True):
        np.testing.assert_allclose(xyz, xyz2)
        np.testing.assert_allclose(rpy, rpy2)


def test_fk_matches_the_urdf_chain_at_random_configurations(arm):
    m, d = arm
    rng = np.random.default_rng(0)
    body = ["right_upper_shoulder", "right_lower_shoulder", "right_upper_elbow"]
    body += ["right_lower_elbow", "right_upper_forearm", "right_lower_forearm", "right_wrist"]
    kin = BaxterKinematics(m)
    for _ in range(25):
        q = rng.uniform(JOINT_LOWER, JOINT_UPPER)
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        frames, hand = urdf_fk(q)
        for name, A in zip(body, frames, strict=True):
            np.testing.assert_allclose(d.body(name).xpos, A[:3, 3], atol=1e-9)
            np.testing.assert_allclose(d.body(name).xmat.reshape(3, 3), A[:3, :3], atol=1e-9)
        ee = hand @ _T((0, 0, EE_OFFSET))
        np.testing.assert_allclose(d.site("right_ee").xpos, ee[:3, 3], atol=1e-6)
        np.testing.assert_allclose(d.site("right_ee").xmat.reshape(3, 3), ee[:3, :3], atol=1e-9)
        # BaxterKinematics.fk returns the same pose (quaternion w, x, y, z)
        pose = kin.fk(q)
        np.testing.assert_allclose(pose[:3], ee[:3, 3], atol=1e-6)
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, pose[3:])
        np.testing.assert_allclose(R.reshape(3, 3), ee[:3, :3], atol=1e-9)


def test_fk_agrees_with_the_equivalent_dh_table(arm):
    """Ju et al.'s DH table is the URDF chain seen from the s0 joint frame; it rounds the
    wrist-to-hand length to 0.2295 m (URDF: 0.115975 + 0.11355 = 0.229525 m)."""
    m, d = arm
    rng = np.random.default_rng(1)
    s0_frame = _T((0, 0, BASE_HEIGHT)) @ _T(ORIGINS[0][0], _rpy(*ORIGINS[0][1]))
    s0_frame = s0_frame @ _T(ORIGINS[1][0])
    for _ in range(25):
        q = rng.uniform(JOINT_LOWER, JOINT_UPPER)
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        hand = np.eye(4)
        hand[:3, 3] = d.body("right_hand").xpos
        hand[:3, :3] = d.body("right_hand").xmat.reshape(3, 3)
        rel = np.linalg.inv(s0_frame) @ hand
        D = dh_fk(q)
        np.testing.assert_allclose(rel[:3, :3], D[:3, :3], atol=1e-9)
        # the only difference is the 25 µm rounding of d7 along the hand axis
        np.testing.assert_allclose(rel[:3, 3], D[:3, 3] + 25e-6 * D[:3, 2], atol=1e-9)


def test_jacobian_matches_finite_differences(arm):
    m, _ = arm
    kin = BaxterKinematics(m)
    q = np.array([0.3, -0.5, 0.1, 1.5, 0.05, 0.6, -0.4])
    J = kin.jacobian(q)
    h = 1e-6
    for j in range(7):
        dq = np.zeros(7)
        dq[j] = h
        p1, p0 = kin.fk(q + dq), kin.fk(q - dq)
        np.testing.assert_allclose(J[:3, j], (p1[:3] - p0[:3]) / (2 * h), atol=1e-6)
        # angular: quaternion difference -> rotation vector
        dq4 = np.zeros(4)
        neg = np.zeros(4)
        mujoco.mju_negQuat(neg, p0[3:])
        mujoco.mju_mulQuat(dq4, p1[3:], neg)
        w = np.zeros(3)
        mujoco.mju_quat2Vel(w, dq4, 2 * h)
        np.testing.assert_allclose(J[3:, j], w, atol=1e-6)


def test_ik_reaches_poses_and_reports_unreachable_ones(arm):
    m, _ = arm
    kin = BaxterKinematics(m)
    ik = dls_ik(m)
    rng = np.random.default_rng(2)
    q_true = np.clip(rng.uniform(JOINT_LOWER, JOINT_UPPER) * 0.3, JOINT_LOWER, JOINT_UPPER)
    q_true[3] = 1.2
    target = kin.fk(q_true)
    q = ik.solve_path(target[None], q_true + 0.1)[0]
    pose = kin.fk(q)
    np.testing.assert_allclose(pose[:3], target[:3], atol=1e-5)
    assert abs(abs(np.dot(pose[3:], target[3:])) - 1) < 1e-8
    with pytest.raises(ValueError, match="not reached"):
        ik.solve_path(np.array([[3.0, 0.0, 1.0]]), q_true)
    with pytest.raises(ValueError, match="targets"):
        ik.solve_path(np.zeros((2, 4)), q_true)


def test_yaw_helpers_round_trip():
    yaw = np.linspace(-3, 3, 7)
    q = yaw_down_quat(yaw)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0)
    np.testing.assert_allclose(quat_to_yaw(q), yaw, atol=1e-12)
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, q[2])
    np.testing.assert_allclose(R.reshape(3, 3)[:, 2], [0, 0, -1], atol=1e-12)
