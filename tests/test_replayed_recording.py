"""The paper's recording protocol: replay the guided motion, estimate the wrench from joint torques.

Kramberger et al. 2016, Fig. 2 and §III-A: the LWR-4's library forces are recorded while the
robot reproduces the guided motion, estimated from its joint torques through its model; the
UR5's are read by its wrist F/T sensor in teach mode (:mod:`sim.insertion.replay`,
:mod:`sim.insertion.joint_torque_wrench`).
"""

from __future__ import annotations

import numpy as np
import pytest

from sim.insertion.demonstrator import demonstrate, record_library
from sim.insertion.env import InsertionEnv
from sim.insertion.joint_torque_wrench import JointTorqueWrench, tool_wrench_from_torques
from sim.insertion.plates import LAB
from sim.insertion.replay import PAPER_RECORDING, SERVO_LAG, replay, resolve_recording


def _static_sag(robot: str) -> float:
    """The servo's static deflection under the uncompensated tool weight (m), measured.

    The robot holds its nominal pre-insertion pose in free space for 0.3 s; the distance
    between the commanded and the reached tool position is ``m g / K`` (models/lwr4.xml:
    the tool below the wrist sensor is not gravity-compensated).
    """
    env = InsertionEnv(robot, "round", 0.04, start_height=0.05)
    env.reset()
    nominal = env.hole_entry_pose.copy()
    nominal[2] += env.start_height
    for _ in range(int(0.3 / env.control_dt)):
        obs = env.step(nominal)
    return float(np.linalg.norm(obs.tcp_pose[:3] - nominal[:3]))


def _servo_bound(robot: str, v_max: float, control_dt: float) -> float:
    """Largest replay error of a path at speed ``v_max`` (m): ramp lag plus static sag.

    A joint PD servo ``tau = kp (q_d - q) - kv qd`` following a ramp at constant speed lags
    it by ``kv qd / kp``: ``SERVO_LAG`` = kv / kp (models/lwr4.xml 400 / 30000 s, ur5.xml
    400 / 20000 s), plus one control period (the IK's target reaches the servo one period
    later; the UR5's targets are interpolated over its 20 ms period); and the guided poses,
    measured under the tool's weight, sag once more when commanded (:func:`_static_sag`).
    """
    return v_max * (SERVO_LAG[robot] + control_dt) + _static_sag(robot)


def test_replay_of_a_known_motion_follows_it_within_the_servo_error():
    # a known free-space motion: 2 cm down at 4 cm/s with a 2 mm lateral sway, then a hold
    env = InsertionEnv("lwr4", "round", 0.04, start_height=0.05)
    obs = env.reset()
    p0 = obs.tcp_pose.copy()
    dt = env.control_dt
    n_move, n_hold = int(0.5 / dt), int(0.3 / dt)
    commands = [p0]
    for k in range(1, n_move + n_hold + 1):
        s = min(k, n_move) * dt
        target = p0.copy()
        target[2] -= 0.04 * s
        target[0] += 0.002 * np.sin(np.pi * s / 0.5)
        env.step(target)
        commands.append(target)
    guided = [o.tcp_pose.copy() for o in env.observations]
    speed = np.max(np.linalg.norm([o.tcp_velocity[:3] for o in env.observations], axis=1))
    sag = np.linalg.norm(guided[-1][:3] - commands[-1][:3])  # the guided motion's own, at rest
    wrench, info = replay(env, guided, 0)
    assert wrench.shape == (len(guided), 6)
    assert 10e-6 < sag < 0.2e-3  # the tool's 4 N on the servo: tens of micrometres
    assert sag == pytest.approx(_static_sag("lwr4"), rel=0.05)
    bound = _servo_bound("lwr4", speed, dt)
    assert 0.3e-3 < bound < 1e-3  # 4 cm/s x (13.3 + 1) ms + the sag, about 0.7 mm
    assert info["max_error_m"] <= bound
    # at rest the lag is gone: the replay ends one static sag below the guided end
    end_error = np.linalg.norm(info["poses"][-1][:3] - guided[-1][:3])
    assert end_error == pytest.approx(sag, rel=0.1)
    # no contact in free space: the estimated wrench is small (the servo's motion only)
    assert np.max(np.abs(wrench[:, :3])) < 0.5


@pytest.mark.parametrize("robot", ["lwr4", "ur5"])
def test_replayed_insertion_follows_the_guided_motion_within_the_servo_lag(robot):
    demo = demonstrate(robot, "round", 0.04, 0, habit_seed=0, physics=LAB, recording="replayed")
    v_max = float(np.max(np.linalg.norm(np.asarray(demo.velocities)[:, :3], axis=1)))
    dt = 1.0 / demo.metadata["control_rate"]
    assert demo.metadata["replay_max_error_m"] <= _servo_bound(robot, v_max, dt)
    assert demo.metadata["wrench_source"] == "joint_torques"


@pytest.mark.parametrize("robot", ["lwr4", "ur5"])
def test_joint_torque_wrench_equals_a_static_external_wrench_and_the_wrist_sensor(robot):
    # a known wrench at the peg tip on a robot holding still in free space
    env = InsertionEnv(robot, "round", 0.04, start_height=0.05)
    obs = env.reset()
    m, d = env.model, env.data
    tool, tcp = m.body("tool").id, m.site("tcp").id
    force, moment = np.array([3.0, -2.0, 8.0]), np.array([0.2, -0.1, 0.05])  # N, N·m at the tip
    est = JointTorqueWrench(env)
    est.reset(obs.jacobian)
    hold = obs.tcp_pose.copy()
    for _ in range(int(0.6 / env.control_dt)):  # 0.6 s: 56 time constants of the 15 Hz filter
        # xfrc_applied acts at the tool's centre of mass: move the moment there
        lever = d.site_xpos[tcp] - d.xipos[tool]
        d.xfrc_applied[tool] = np.concatenate([force, moment + np.cross(lever, force)])
        obs = env.step(hold)
        w = est.update(obs.jacobian)
    r = d.site_xmat[tcp].reshape(3, 3)
    known = np.concatenate([r.T @ force, r.T @ moment])
    # static and settled, the model exact: within 0.1 % of the load. A wrong moment point
    # (the flange, 0.25 m above the tip) would be off by ~2 N·m, a wrong frame by ~8 N.
    tol = 1e-3 * np.linalg.norm(force)
    np.testing.assert_allclose(w, known, atol=tol)
    np.testing.assert_allclose(obs.wrench, known, atol=tol)


@pytest.mark.parametrize("robot", ["lwr4", "ur5"])
def test_joint_torque_wrench_equals_the_wrist_sensor_pressing_still_on_the_bottom(robot):
    demo, env = demonstrate(
        robot, "round", 0.04, 0, habit_seed=0, physics=LAB, recording="replayed", return_env=True
    )
    est, sensor = np.asarray(demo.wrench)[-1], env.obs.wrench  # the replay's last sample
    assert env.obs.insertion_depth > 0.04 - 1e-3  # on the bottom
    assert sensor[2] > 1.0  # pressed: Fz of the environment on the peg, upwards
    # quasi-static (the press's last command changes slowly): within 2 % of the force; the
    # UR5's estimate is filtered at its 50 Hz control rate, the sensor's at 1 kHz
    np.testing.assert_allclose(est[:3], sensor[:3], atol=0.02 * np.linalg.norm(sensor[:3]))


def test_tool_wrench_from_torques_inverts_the_jacobian_transpose():
    rng = np.random.default_rng(3)
    jac = rng.normal(size=(6, 7))
    rot, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    w_world = np.array([1.0, -2.0, 3.0, 0.1, 0.2, -0.3])
    w_tool = tool_wrench_from_torques(jac.T @ w_world, jac, rot)
    np.testing.assert_allclose(w_tool, np.concatenate([rot.T @ w_world[:3], rot.T @ w_world[3:]]))


def test_replayed_library_has_lower_landing_spikes_than_the_guided_one():
    # the replay records no teacher's hand: the wrench is the robot's own, and the landing on
    # the bottom (a 35-80 N spike under the guiding hand, issue 19) is lower
    d = demonstrate("lwr4", "round", 0.04, 0, habit_seed=0, physics=LAB, recording="replayed")
    peak = float(np.max(np.linalg.norm(np.asarray(d.wrench)[:, :3], axis=1)))
    assert peak < d.metadata["guided_peak_force_N"]


@pytest.mark.parametrize("bad", ["replay", "paper", "", 3, "GUIDED"])
def test_recording_is_validated_naming_the_argument(bad):
    with pytest.raises(ValueError, match="recording"):
        resolve_recording(bad, "lwr4")
    with pytest.raises(ValueError, match="recording"):
        demonstrate("lwr4", "round", 0.04, 0, recording=bad)
    with pytest.raises(ValueError, match="recording"):
        record_library("ur5", "round", (0.04,), recording=bad)


def test_experiment_and_reproduce_refuse_a_bad_recording_before_running():
    from sim.insertion.experiment import run_insertion_experiment
    from sim.insertion.sensitivity import run_insertion_sensitivity
    from sim.reproduce import run_reproduce

    with pytest.raises(ValueError, match="recording"):
        run_insertion_experiment(quick=True, quiet=True, figures=False, recording="x")
    with pytest.raises(ValueError, match="recording"):
        run_insertion_sensitivity({"variability": (1.0,)}, 1, 1, recording="x")
    with pytest.raises(ValueError, match="recording"):
        run_reproduce(seeds=1, quick=True, progress=False, recording="x")


def test_cli_refuses_a_bad_recording(capsys):
    from sim.cli import main

    for cmd in ("insertion", "reproduce", "sensitivity"):
        assert main([cmd, "--recording", "bogus"]) == 2  # before anything runs
        err = capsys.readouterr().err
        assert "--recording" in err and "bogus" in err


def test_default_is_the_papers_per_robot():
    assert PAPER_RECORDING == {"lwr4": "replayed", "ur5": "guided"}
    assert resolve_recording(None, "lwr4") == "replayed"
    assert resolve_recording(None, "ur5") == "guided"
    for robot, mode, source in (
        ("lwr4", "replayed", "joint_torques"),
        ("ur5", "guided", "wrist_sensor"),
    ):
        default = demonstrate(robot, "round", 0.04, 0, habit_seed=0, physics=LAB)
        explicit = demonstrate(robot, "round", 0.04, 0, habit_seed=0, physics=LAB, recording=mode)
        assert default.metadata["recording"] == mode
        assert default.metadata["wrench_source"] == source
        np.testing.assert_array_equal(np.asarray(default.wrench), np.asarray(explicit.wrench))
        np.testing.assert_array_equal(np.asarray(default.motion), np.asarray(explicit.motion))


def test_replayed_and_guided_share_the_motion_and_the_segmentation():
    kw = {"habit_seed": 0, "physics": LAB}
    rep = demonstrate("lwr4", "round", 0.04, 0, recording="replayed", **kw)
    gui = demonstrate("lwr4", "round", 0.04, 0, recording="guided", **kw)
    np.testing.assert_array_equal(np.asarray(rep.motion), np.asarray(gui.motion))
    np.testing.assert_array_equal(np.asarray(rep.t), np.asarray(gui.t))
    assert rep.metadata["segmented_at"] == gui.metadata["segmented_at"]
    assert not np.array_equal(np.asarray(rep.wrench), np.asarray(gui.wrench))


def test_cli_parses_recording_into_the_experiments_argument():
    from sim.cli.parsers import recording_mode

    assert recording_mode("paper") is None
    assert recording_mode("replayed") == "replayed"
    assert recording_mode("guided") == "guided"
