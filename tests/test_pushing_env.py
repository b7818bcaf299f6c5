"""BaxterPushingEnv: box physics, servo stability, wrench estimation, safety, the taught push."""

import mujoco
import numpy as np
import pytest

from sim.faults import SafetyLimits, SafetyStop, SimulationFault
from sim.pushing.baxter_env import (
    BOX_HALF_EXTENTS,
    BOX_MASS,
    MU_BOX_TABLE,
    MU_GRIPPER_BOX,
    TABLE_TOP,
    BaxterPushingEnv,
    PushObservation,
    default_push_path,
    default_safety_limits,
)
from sim.robots.baxter import JOINT_LOWER, JOINT_UPPER, SPEED_LIMITS, BaxterKinematics

G = 9.81
EXACT = {"wrench_noise": 0.0, "placement_noise": 0.0, "yaw_noise": 0.0}  # no random parts


@pytest.fixture(scope="module")
def env():
    return BaxterPushingEnv(**EXACT)


def _park_box(env, x=0.95, y=0.1):
    """Move the box away from the gripper (at rest on the table)."""
    d = env.data
    box = d.joint("box_free")  # MuJoCo's named access
    box.qpos[:] = (x, y, TABLE_TOP + BOX_HALF_EXTENTS[2], 1, 0, 0, 0)
    box.qvel[:] = 0
    mujoco.mj_forward(env.model, d)


def test_scene_box_table_and_friction_as_documented(env):
    m = env.model
    g = m.geom("box_geom")
    np.testing.assert_allclose(g.size, [0.04, 0.04, 0.0475])
    np.testing.assert_allclose(m.body("box").mass[0], 5.0)
    assert BOX_MASS == 5.0
    np.testing.assert_allclose(m.geom("table_top").pos[2] + m.geom("table_top").size[2], 0.75)
    # MuJoCo takes the larger coefficient of a pair
    mu_bt = max(g.friction[0], m.geom("table_top").friction[0])
    mu_gb = max(g.friction[0], m.geom("right_gripper_fingers").friction[0])
    assert mu_bt == pytest.approx(MU_BOX_TABLE)
    assert mu_gb == pytest.approx(MU_GRIPPER_BOX)
    # closed gripper: 4 cm wide pushing face
    assert 2 * m.geom("right_gripper_fingers").size[0] == pytest.approx(0.04)


def test_box_at_rest_stays_still_and_sliding_needs_mu_m_g(env):
    env.reset()
    _park_box(env)
    d = env.data
    bid = env.model.body("box").id
    start = env.box_pose.copy()
    for _ in range(500):
        env.step(env.q_home)
    np.testing.assert_allclose(env.box_pose, start, atol=2e-5)

    # below the friction limit (half of it): the box sticks
    for _ in range(500):
        d.xfrc_applied[bid, :3] = (0.0, 0.5 * MU_BOX_TABLE * BOX_MASS * G, 0.0)
        env.step(env.q_home)
    assert abs(env.box_pose[1] - start[1]) < 1e-4

    # sideways (+y) at constant speed with a velocity servo on the box: the force needed is
    # the Coulomb friction mu m g (closed form)
    v_des, k, ki = 0.05, 500.0, 2e4
    forces, integral = [], 0.0
    for i in range(1200):
        e = v_des - d.joint("box_free").qvel[1]
        integral += e * env.control_dt
        f = k * e + ki * integral
        d.xfrc_applied[bid, :3] = (0.0, f, 0.0)
        env.step(env.q_home)
        if i >= 600:
            forces.append(f)
    d.xfrc_applied[bid] = 0
    expected = MU_BOX_TABLE * BOX_MASS * G
    assert np.mean(forces) == pytest.approx(expected, rel=0.03)
    assert d.joint("box_free").qvel[1] == pytest.approx(v_des, rel=0.05)
    # it slid flat: no tipping, yaw kept
    assert abs(env.box_pose[2]) < 1e-3
    assert d.joint("box_free").qpos[2] == pytest.approx(TABLE_TOP + BOX_HALF_EXTENTS[2], abs=2e-4)


def test_servo_is_stable_under_random_joint_targets():
    env = BaxterPushingEnv(safety=SafetyLimits(), **EXACT)
    env.reset()
    rng = np.random.default_rng(3)
    lo, hi = JOINT_LOWER + 0.05, JOINT_UPPER - 0.05
    target = env.q_home.copy()
    for k in range(1000):
        if k % 100 == 0:
            target = rng.uniform(lo, hi)
        obs = env.step(target)
    assert all(w.number == 0 for w in env.data.warning)
    assert np.all(np.isfinite(obs.q)) and np.all(np.isfinite(obs.wrench))
    # effort limits respected: the joint torque never exceeds them
    assert np.all(np.abs(env.data.qfrc_actuator[:7]) <= env.effort_limits + 1e-9)


def test_servo_tracks_a_held_target_within_a_milliradian():
    # a step target: the servo torque jumps, which the gravity-only wrench estimate would
    # read as a large external force, so no force limit here
    env = BaxterPushingEnv(safety=SafetyLimits(), **EXACT)
    env.reset()
    q_t = env.q_home + np.array([0.05, -0.05, 0.05, 0.05, -0.1, 0.1, 0.1])
    for _ in range(1500):
        obs = env.step(q_t)
    np.testing.assert_allclose(obs.q, q_t, atol=1e-3)
    assert np.abs(obs.qd).max() < 1e-3


def test_observation_fields_and_interface(env):
    obs = env.reset()
    assert isinstance(obs, PushObservation)
    assert env.n_joints == 7 and len(env.joint_names) == 7
    assert env.joint_names[0] == "right_s0" and env.joint_names[-1] == "right_w2"
    assert obs.q.shape == obs.qd.shape == (7,)
    assert obs.ee_pose.shape == (7,) and obs.wrench.shape == (6,)
    assert obs.jacobian.shape == (6, 7) and obs.box_pose.shape == (3,)
    assert obs["t"] == obs.t == 0.0 and obs.stop_reason is None
    np.testing.assert_allclose(obs.q, env.q_home)
    np.testing.assert_allclose(obs.box_pose, env.box_start_pose, atol=1e-12)
    # the gripper points down, its pushing face 2 cm behind the box
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, obs.ee_pose[3:])
    R = R.reshape(3, 3)
    np.testing.assert_allclose(R[:, 2], [0, 0, -1], atol=1e-5)
    face_normal = R[:, 1]
    to_box = obs.box_pose[:2] - obs.ee_pose[:2]
    assert np.linalg.norm(to_box) == pytest.approx(0.04 + 0.01 + 0.02, abs=1e-4)
    np.testing.assert_allclose(face_normal[:2], to_box / np.linalg.norm(to_box), atol=1e-4)
    assert obs.ee_pose[2] == pytest.approx(TABLE_TOP + 0.05, abs=1e-5)
    # IK of positions only keeps the start orientation
    targets = obs.ee_pose[:3] + np.array([[0.0, 0.0, 0.0], [0.02, 0.01, 0.0], [0.04, 0.02, 0.01]])
    qs = env.ik(targets)
    poses = env.fk(qs)
    np.testing.assert_allclose(poses[:, :3], targets, atol=1e-5)
    np.testing.assert_allclose(np.abs(poses[:, 3:] @ obs.ee_pose[3:]), 1.0, atol=1e-6)
    # the Jacobian is the one of BaxterKinematics at the same joints
    kin = BaxterKinematics(env.model)
    np.testing.assert_allclose(obs.jacobian, kin.jacobian(obs.q), atol=1e-12)
    obs = env.step(env.q_home)
    assert obs.t == pytest.approx(env.control_dt)
    rec = env.recording(params={"wrist_angle": 0.45}, note="x")
    assert rec.kind == "joint" and rec.motion.shape == (2, 7)
    assert rec.metadata["note"] == "x" and rec.metadata["stop_reason"] is None
    assert np.array(rec.metadata["box_path"]).shape == (2, 3)
    assert env.box_path.shape == (2, 3) and env.ee_path.shape == (2, 7)


def test_misplacement_moves_the_box_start_forward():
    a = BaxterPushingEnv(**EXACT)
    b = BaxterPushingEnv(misplacement=0.05, box_yaw=0.1, **EXACT)
    np.testing.assert_allclose(b.box_start_pose - a.box_start_pose, [0.05, 0.0, 0.1])
    np.testing.assert_allclose(b.reset().box_pose, b.box_start_pose, atol=1e-12)
    with pytest.raises(ValueError, match="wrench_source"):
        BaxterPushingEnv(wrench_source="magic")
    with pytest.raises(ValueError, match="compensation"):
        BaxterPushingEnv(wrench_source="wrist_sensor", compensation="dynamics")
    with pytest.raises(ValueError, match="placement_noise"):
        BaxterPushingEnv(placement_noise=-1.0)
    with pytest.raises(ValueError, match="control_dt"):
        BaxterPushingEnv(control_dt=0.0015)


def test_slower_control_rate_holds_the_command_over_physics_steps():
    env = BaxterPushingEnv(control_dt=0.004, sensor_tau=0.0, **EXACT)
    env.reset()
    hand = env.model.body("right_hand").id
    env.data.xfrc_applied[hand, :3] = (0.0, 8.0, 0.0)  # at the hand's centre of mass
    for _ in range(150):
        obs = env.step(env.q_home)
    env.data.xfrc_applied[hand] = 0
    assert obs.t == pytest.approx(150 * 0.004)
    np.testing.assert_allclose(obs.wrench[:3], [0.0, 8.0, 0.0], atol=0.02)


def test_placement_and_sensor_noise_are_seeded():
    starts = [BaxterPushingEnv(seed=s).box_start_pose for s in (0, 0, 1)]
    np.testing.assert_array_equal(starts[0], starts[1])
    assert np.linalg.norm(starts[0][:2] - starts[2][:2]) > 1e-5
    env = BaxterPushingEnv(seed=4, placement_noise=0.0, yaw_noise=0.0, sensor_tau=0.0)
    env.reset()
    W = np.array([env.step(env.q_home).wrench for _ in range(400)])
    # white noise of 0.2 N on the forces (the arm at rest reads no force otherwise)
    assert np.std(W[:, :3]) == pytest.approx(0.2, rel=0.1)
    assert np.std(W[:, 3:]) == pytest.approx(0.2 * 0.02, rel=0.1)


@pytest.mark.parametrize(
    ("source", "compensation"),
    [("joint_torque", "gravity"), ("joint_torque", "dynamics"), ("wrist_sensor", "gravity")],
)
def test_known_external_force_is_recovered(source, compensation):
    env = BaxterPushingEnv(wrench_source=source, compensation=compensation, sensor_tau=0.0, **EXACT)
    obs = env.reset()
    np.testing.assert_allclose(obs.wrench, 0.0, atol=1e-6)
    m, d = env.model, env.data
    hand = m.body("right_hand").id
    F = np.array([6.0, -12.0, 4.0])
    M = np.array([0.3, -0.2, 0.4])
    for _ in range(600):
        p, c = d.site("right_ee").xpos, d.xipos[hand]
        d.xfrc_applied[hand, :3] = F
        d.xfrc_applied[hand, 3:] = M + np.cross(p - c, F)  # pure force F at the ee site
        obs = env.step(env.q_home)
    d.xfrc_applied[hand] = 0
    np.testing.assert_allclose(obs.wrench[:3], F, atol=0.02)
    np.testing.assert_allclose(obs.wrench[3:], M, atol=0.005)


def test_free_motion_reads_no_force_after_compensation():
    path = default_push_path()
    t, q = path.resample(0.001)
    qd = np.gradient(q, t, axis=0)
    peaks = {}
    for source, comp in (("joint_torque", "dynamics"), ("joint_torque", "gravity")):
        env = BaxterPushingEnv(wrench_source=source, compensation=comp, with_box=False, **EXACT)
        env.reset()
        W = np.array([env.step(q[k], qd[k]).wrench for k in range(0, len(t), 2)])
        peaks[comp] = np.abs(W[:, :3]).max()
    assert peaks["dynamics"] < 0.05
    # the robot's own gravity-only estimate shows the self-motion forces (Girgin and Ugur: <= 2 N)
    assert 0.05 < peaks["gravity"] < 3.0


def test_excessive_force_triggers_a_protective_stop():
    limits = default_safety_limits()
    limits.max_force = 20.0
    env = BaxterPushingEnv(sensor_tau=0.0, safety=limits, **EXACT)
    env.reset()
    hand = env.model.body("right_hand").id
    env.data.xfrc_applied[hand, :3] = (0.0, 25.0, 0.0)
    with pytest.raises(SafetyStop, match="force"):
        for _ in range(200):
            env.step(env.q_home)
    assert "force" in env.stop_reason
    rec = env.recording()
    assert "force" in rec.metadata["stop_reason"]
    with pytest.raises(RuntimeError, match="reset"):
        env.step(env.q_home)
    env.data.xfrc_applied[hand] = 0
    assert env.reset().stop_reason is None


def test_joint_speed_limit_triggers_a_protective_stop(env):
    env.reset()
    q_t = env.q_home.copy()
    q_t[6] += 1.5  # a step the 4 rad/s wrist limit cannot follow without exceeding it
    with pytest.raises(SafetyStop, match="right_w2 speed"):
        for _ in range(300):
            env.step(q_t)
    assert SPEED_LIMITS[6] == 4.0


def test_nan_command_is_rejected_without_touching_the_state(env):
    env.reset()
    q = env.q_home.copy()
    q[2] = np.nan
    t0 = env.data.time
    with pytest.raises(ValueError, match="q_target"):
        env.step(q)
    with pytest.raises(ValueError, match="qd_target"):
        env.step(env.q_home, np.full(7, np.inf))
    assert env.data.time == t0 and env.stop_reason is None
    assert env.step(env.q_home).t == pytest.approx(t0 + env.control_dt)
    env.reset()
    # a NaN slipped past the environment into MuJoCo is caught by the physics guard
    env.data.ctrl[0] = np.nan
    mujoco.mj_step2(env.model, env.data)
    with pytest.raises(SimulationFault, match="BADCTRL"):
        env.guard.check()


def test_default_push_path_is_feasible_for_the_three_wrist_angles():
    ends, starts = {}, []
    for angle in (0.7, 0.45, 0.2):
        p = default_push_path(angle)
        assert p.q[-1, 6] == pytest.approx(angle, abs=1e-3)
        assert p.final_wrist_angle == pytest.approx(angle, abs=1e-3)
        assert np.all(p.q >= JOINT_LOWER) and np.all(p.q <= JOINT_UPPER)
        speed = np.abs(np.diff(p.q, axis=0)).max(axis=0) / np.diff(p.t).min()
        assert np.all(speed < 0.5 * SPEED_LIMITS)
        # planar, curved, 25 cm, at the pushing height, gripper pointing down
        xy = p.planar[:, :2]
        assert np.sum(np.linalg.norm(np.diff(xy, axis=0), axis=1)) == pytest.approx(0.25, 1e-3)
        np.testing.assert_allclose(p.ee_poses[:, 2], TABLE_TOP + 0.05)
        starts.append(p.q[0])
        ends[angle] = p.planar[-1, 2]
    # the same start (q_home) for every final wrist angle
    np.testing.assert_allclose(starts[0], starts[1], atol=1e-9)
    np.testing.assert_allclose(starts[0], starts[2], atol=1e-9)
    # the same path, the gripper turned by the wrist difference at the end
    assert ends[0.2] - ends[0.7] == pytest.approx(0.5, abs=2e-3)
    with pytest.raises(ValueError, match="final_wrist_angle"):
        default_push_path(2.0)


def test_taught_push_moves_the_box_to_the_target():
    env = BaxterPushingEnv()
    t, q = env.default_push_path()
    np.testing.assert_allclose(q[0], env.q_home, atol=1e-9)
    qd = np.gradient(q, t, axis=0)
    env.reset()
    contact = []
    for k in range(len(t)):
        obs = env.step(q[k], qd[k])
        contact.append(obs.contact)
    contact = np.array(contact)
    err = np.linalg.norm(obs.box_pose[:2] - env.box_target_pose[:2])
    assert err < 0.03
    assert abs(obs.box_pose[2] - env.box_target_pose[2]) < 0.1
    # the box moved 25 cm and was in contact from about 1 s to the end
    assert np.linalg.norm(obs.box_pose[:2] - env.box_start_pose[:2]) > 0.2
    assert contact[-1000:].mean() > 0.9
    # the pushing force points back at the gripper (on the end effector: against the push)
    push_dir = env.box_target_pose[:2] - env.box_start_pose[:2]
    push_dir /= np.linalg.norm(push_dir)
    F = env.wrench_history[len(t) // 2]
    assert F[:2] @ push_dir < -5.0


def test_final_wrist_angle_orders_the_final_box_heading():
    """Girgin and Ugur §III-G: the wrist angle sets the final position; here the box ends turned
    more the smaller the final right_w2 (the gripper turns it further left)."""
    env = BaxterPushingEnv(**EXACT)
    yaw = {}
    for angle in (0.7, 0.45, 0.2):
        t, q = env.default_push_path(angle)
        qd = np.gradient(q, t, axis=0)
        env.reset()
        for k in range(len(t)):
            obs = env.step(q[k], qd[k])
        for _ in range(1000):  # settle: the servo catches up with the end of the path
            obs = env.step(q[-1])
        yaw[angle] = obs.box_pose[2]
    assert yaw[0.7] + 0.2 < yaw[0.45] < yaw[0.2] - 0.1


def test_pushing_the_box_straight_at_constant_speed_reads_the_friction_force():
    """The gripper pushes the box 12 cm forward at 5 cm/s: the measured pushing force is
    the Coulomb friction of the box on the table, mu (m g + Fz), where Fz is the vertical
    friction the gripper face exerts on the box (the box tilts minutely in its friction)."""
    from scipy.interpolate import CubicSpline

    readings = {}
    for source in ("joint_torque", "wrist_sensor"):
        env = BaxterPushingEnv(wrench_source=source, **EXACT)
        p0 = env.fk(env.q_home)
        t = np.arange(0.0, 3.0 + 1e-9, 0.01)
        v, ramp = 0.05, 0.5
        s = np.where(t < ramp, 0.5 * v * t**2 / ramp, v * (t - ramp / 2))
        poses = np.tile(p0, (len(t), 1))
        poses[:, 0] += s
        spline = CubicSpline(t, env.ik(poses), axis=0)
        tt = np.arange(0.0, 3.0 + 1e-9, 0.001)
        Q, QD = spline(tt), spline(tt, 1)
        env.reset()
        W = np.array([env.step(Q[k], QD[k]).wrench for k in range(len(tt))])
        steady = tt > 1.5
        box_x = env.box_path[1:, 0]
        assert np.all(env.contact_history[1:][steady])
        np.testing.assert_allclose(np.gradient(box_x, 0.001)[steady].mean(), v, rtol=0.02)
        F = W[steady].mean(axis=0)
        expected = MU_BOX_TABLE * (BOX_MASS * G + F[2])
        assert -F[0] == pytest.approx(expected, rel=0.05)
        assert abs(F[1]) < 0.5
        readings[source] = F
    np.testing.assert_allclose(readings["joint_torque"][:3], readings["wrist_sensor"][:3], atol=0.3)


def test_damped_pinv_coupling_keeps_the_correction_in_the_table_plane():
    """A missing expected -x force (-10 N, no box): J^T (Girgin and Ugur, eq. 5) also lifts the
    gripper on this 7-DoF arm; the optional damped pseudo-inverse mapping moves it along +x
    only (static offset K1 * 10 N / (alpha_z beta_z) = 1.3 cm for K1 = 0.2)."""
    from asm.coupling import ForceCoupling
    from sim.pushing.demonstrator import execute_push, make_env, teach_dmp

    dmp = teach_dmp(make_env("baxter"), duration=1.0)
    prof = lambda s: np.array([-10.0, 0.0, 0.0])  # noqa: E731  (Fx, Fy, Mz)
    free = execute_push(make_env("baxter", seed=2), dmp, remove_box=True, settle=0.0)
    d = {}
    for mapping in ("transpose", "damped_pinv"):
        res = execute_push(
            make_env("baxter", seed=2),
            dmp,
            profile=prof,
            coupling=ForceCoupling(K1=0.2, channels=(0, 1, 5), mapping=mapping),
            remove_box=True,
            settle=0.0,
        )
        assert res.stop_reason is None
        d[mapping] = res.ee_path[:, :3] - free.ee_path[:, :3]
    assert d["transpose"][-1, 0] > 0.01 and np.abs(d["transpose"][:, 2]).max() > 0.005
    assert d["damped_pinv"][-1, 0] > 0.015 and np.abs(d["damped_pinv"][:, 2]).max() < 0.002


def test_rest_posture_is_the_scene_keyframe_and_paths_resample_within_bounds():
    from sim.models import model_path

    from sim.pushing.baxter_scene import rest_posture

    m = mujoco.MjModel.from_xml_path(str(model_path("baxter_push_scene.xml")))
    r = rest_posture()
    np.testing.assert_array_equal(r[:6], m.key("push_rest").qpos[:6])
    np.testing.assert_allclose(r[:6], [0.45, -0.45, 0.0, 1.7, 0.0, 0.6])
    assert np.isnan(r[6])  # no preference on right_w2
    path = default_push_path()
    t, q = path.resample(0.002)
    assert t[-1] == pytest.approx(4.0) and q.shape == (2001, 7)
    np.testing.assert_allclose(q[::5], path.q, atol=1e-12)  # the spline passes the samples
    with pytest.raises(ValueError, match="dt"):
        path.resample(1e300)
