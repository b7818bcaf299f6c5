"""Forward kinematics of the robot models against the published kinematic parameters
(the robots' sources in ``models/README_*.md``), and a stability check of each insertion scene."""

import mujoco
import numpy as np
import pytest

from sim.faults import PhysicsGuard
from sim.insertion.env import InsertionEnv
from sim.robots.arms import ROBOTS, forward_kinematics, get_robot, preinsertion_configuration


def _dh(theta, d, a, alpha):
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _tz(z):
    t = np.eye(4)
    t[2, 3] = z
    return t


# KUKA LWR 4, standard DH (ROBOTS.md): base -> A2 0.3105 m, flange offset 0.078 m
LWR_ALPHA = [np.pi / 2, -np.pi / 2, -np.pi / 2, np.pi / 2, np.pi / 2, -np.pi / 2, 0.0]
LWR_D = [0.0, 0.0, 0.40, 0.0, 0.39, 0.0, 0.0]
# UR5, standard DH (Universal Robots' published values)
UR5_D = [0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823]
UR5_A = [0.0, -0.425, -0.39225, 0.0, 0.0, 0.0]
UR5_ALPHA = [np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0]


def lwr_dh_fk(q):
    t = _tz(0.11 + 0.2005)
    for i in range(7):
        t = t @ _dh(q[i], LWR_D[i], 0.0, LWR_ALPHA[i])
    return t @ _tz(0.078)


def ur5_dh_fk(q):
    t = np.eye(4)
    for i in range(6):
        t = t @ _dh(q[i], UR5_D[i], UR5_A[i], UR5_ALPHA[i])
    return t


def test_lwr4_flange_height_at_zero():
    p, r = forward_kinematics("lwr4", np.zeros(7))
    np.testing.assert_allclose(p, [0.0, 0.0, 1.1785], atol=1e-9)
    np.testing.assert_allclose(r, np.eye(3), atol=1e-9)


def test_lwr4_matches_dh_at_random_configurations():
    desc = get_robot("lwr4")
    rng = np.random.default_rng(1)
    for _ in range(20):
        q = rng.uniform(desc.lower, desc.upper)
        p, r = forward_kinematics("lwr4", q)
        t = lwr_dh_fk(q)
        np.testing.assert_allclose(p, t[:3, 3], atol=1e-6)
        np.testing.assert_allclose(r, t[:3, :3], atol=1e-6)


def test_ur5_zero_pose_published_numbers():
    # q = 0: x = a2 + a3, y = -(d4 + d6), z = d1 - d5
    p, _ = forward_kinematics("ur5", np.zeros(6))
    np.testing.assert_allclose(p, [-0.81725, -0.19145, -0.005491], atol=1e-6)


def test_ur5_matches_dh_at_random_configurations():
    rng = np.random.default_rng(2)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 6)
        p, r = forward_kinematics("ur5", q)
        t = ur5_dh_fk(q)
        np.testing.assert_allclose(p, t[:3, 3], atol=1e-6)
        np.testing.assert_allclose(r, t[:3, :3], atol=1e-6)


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_model_limits_match_description(name):
    desc = get_robot(name)
    env = InsertionEnv(robot=name, depth=0.05)
    m = env.model
    for i, jn in enumerate(desc.joint_names):
        np.testing.assert_allclose(m.joint(jn).range, [desc.lower[i], desc.upper[i]], atol=1e-4)
        np.testing.assert_allclose(
            m.actuator(jn).forcerange, [-desc.max_torque[i], desc.max_torque[i]]
        )
    assert env.joint_names == list(desc.joint_names)


def test_lwr4_link_masses():
    m = mujoco.MjModel.from_xml_path(str(__import__("sim.models").models.model_path("lwr4.xml")))
    masses = [m.body(f"lwr4_link{i}").mass[0] for i in range(1, 8)]
    np.testing.assert_allclose(masses, [4, 4, 3, 2.7, 1.7, 1.8, 0.3])


def test_forward_kinematics_rejects_bad_q():
    with pytest.raises(ValueError, match="q: expected 7"):
        forward_kinematics("lwr4", np.zeros(6))
    with pytest.raises(ValueError, match="robot"):
        forward_kinematics("kuka", np.zeros(7))


@pytest.mark.parametrize("robot,peg", [("lwr4", "round"), ("lwr4", "square"), ("ur5", "round")])
def test_scene_stable_under_random_joint_targets(robot, peg):
    """1 s of random joint position targets within the ranges: no warning, no fault."""
    env = InsertionEnv(robot=robot, peg=peg, depth=0.08, contact_culling=False)
    m, d = env.model, env.data
    desc = get_robot(robot)
    mujoco.mj_resetData(m, d)
    d.qpos[: desc.n_joints] = env.q_preinsertion
    guard = PhysicsGuard(m, d)
    rng = np.random.default_rng(0)
    lo = np.maximum(m.actuator_ctrlrange[:, 0], -np.pi)
    hi = np.minimum(m.actuator_ctrlrange[:, 1], np.pi)
    for _ in range(10):
        d.ctrl[:] = rng.uniform(lo, hi)
        for _ in range(100):
            mujoco.mj_step(m, d)
            guard.check()  # raises SimulationFault on any MuJoCo warning or blow-up
    assert np.all(np.isfinite(d.qpos))
    assert d.time == pytest.approx(1.0)


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_preinsertion_configuration_puts_the_tip_above_the_hole(name):
    desc = get_robot(name)
    q = preinsertion_configuration(name, height=0.005)
    assert np.all(q >= desc.lower) and np.all(q <= desc.upper)
    p, r = forward_kinematics(name, q, site="tcp")
    np.testing.assert_allclose(p, desc.hole_entry + np.array([0, 0, 0.005]), atol=1e-9)
    np.testing.assert_allclose(r, np.eye(3), atol=1e-8)
    # the peg points down: the flange is a peg length above the tip
    pf, _ = forward_kinematics(name, q)
    np.testing.assert_allclose(pf - p, [0, 0, desc.peg_length], atol=1e-9)


@pytest.mark.parametrize("robot", ["lwr4", "ur5"])
def test_home_is_the_model_keyframe(robot):
    """The home pose lives in the MJCF (keyframe ``home``), qpos and ctrl alike."""
    from sim.models import model_path

    from sim.robots.arms import home_configuration

    desc = get_robot(robot)
    m = mujoco.MjModel.from_xml_path(str(model_path(desc.model_file)))
    key = m.key("home")
    np.testing.assert_array_equal(home_configuration(robot), key.qpos[: desc.n_joints])
    np.testing.assert_array_equal(desc.home, key.ctrl)
    expected = {
        "lwr4": [0.0, -0.6, 0.0, 1.5, 0.0, -1.0, 0.0],
        "ur5": [0.0, -1.6, -1.6, -1.5, 1.5708, -1.5708],
    }[robot]
    np.testing.assert_array_equal(desc.home, expected)  # the experiments' seed, unchanged
