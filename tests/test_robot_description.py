"""Your own robot: an arm file asm does not ship runs the insertion, from the API and the CLI.

The arms are written in the test with ``mujoco.MjSpec`` (tests/_foreign_arms.py) with a mesh
asset and names asm does not use: a 7-joint arm with position actuators (the Menagerie's
``<general>`` habit) and a 6-joint arm with torque motors.
"""

from __future__ import annotations

import json
import math
import pickle
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from sim.robots.arms import ROBOTS, RobotDescription, forward_kinematics, get_robot
from sim.robots.gains import admittance_gains, cartesian_report
from sim.robots.mjcf_arm import SERVO_BANDWIDTH
from tests._foreign_arms import READY7, write_arm


@pytest.fixture(scope="module")
def arm7(tmp_path_factory) -> Path:
    return write_arm(tmp_path_factory.mktemp("arm7"), 7, "position")


@pytest.fixture(scope="module")
def arm6(tmp_path_factory) -> Path:
    return write_arm(tmp_path_factory.mktemp("arm6"), 6, "motor")


def test_position_actuators_are_found_by_transmission_not_by_name(arm7):
    desc = RobotDescription.from_mjcf(arm7, tool="flange", home="ready")
    assert desc.joint_names == tuple(f"j{i}" for i in range(1, 8))
    assert desc.drive == "position"
    # the file's gains (gainprm, -biasprm) and force ranges, kept
    assert desc.servo_kp == (30000.0,) * 5 + (8000.0,) * 2
    assert desc.servo_kv == (400.0,) * 5 + (60.0,) * 2
    np.testing.assert_array_equal(desc.max_torque, 150.0)
    np.testing.assert_allclose(desc.home, READY7)
    m = desc.build_spec().compile()
    # asm's actuators, named after the joints, in the joints' order; only the peg collides
    assert [m.actuator(i).name for i in range(m.nu)] == list(desc.joint_names)
    np.testing.assert_allclose(m.actuator_gainprm[:7, 0], desc.servo_kp)
    colliding = [m.geom(i).name for i in range(m.ngeom) if m.geom_contype[i] != 0]
    assert colliding == ["peg"]
    assert m.opt.timestep == 0.001
    # gravity compensated arm; the tool (below the sensor) is not
    assert all(m.body_gravcomp[m.body(f"link_{i}").id] == 1.0 for i in range(1, 8))
    assert m.body_gravcomp[m.body("tool").id] == 0.0


def test_torque_motors_get_asms_joint_servo_with_the_documented_gains(arm6):
    desc = RobotDescription.from_mjcf(arm6, tool="flange", home="ready")
    assert desc.drive == "servo"
    # torque limit of a motor: gear x control range = 100 x 1.5
    np.testing.assert_allclose(desc.max_torque, 150.0)
    # kp = M_ii w^2, kv = 2 w M_ii: the last joint turns only its own link about z, so its
    # M_ii is that link's inertia about the axis (0.01 kg m^2) plus the armature (0.2)
    w = 2 * math.pi * SERVO_BANDWIDTH
    assert desc.servo_kp[-1] == pytest.approx(0.21 * w * w, rel=1e-9)
    assert desc.servo_kv[-1] == pytest.approx(2 * w * 0.21, rel=1e-9)
    np.testing.assert_allclose(np.array(desc.servo_kv) / desc.servo_kp, 2 / w)
    m = desc.build_spec().compile()
    assert m.nu == 6 and all(m.actuator_biastype[:6] == mujoco.mjtBias.mjBIAS_AFFINE)


def test_the_tool_sits_at_the_tool_frame_pointing_down_at_the_pre_insertion_pose(arm7):
    desc = RobotDescription.from_mjcf(arm7, tool="flange", home="ready")
    q = np.array(READY7)
    flange_p, _ = forward_kinematics(desc, q, site="ft_sensor")
    tip_p, _ = forward_kinematics(desc, q, site="tcp")
    # the peg tip is 0.25 m out of the flange, along the flange's z axis
    m = mujoco.MjModel.from_xml_path(str(arm7))
    d = mujoco.MjData(m)
    d.qpos[:7] = q
    mujoco.mj_kinematics(m, d)
    site = m.site("flange").id
    np.testing.assert_allclose(flange_p, d.site_xpos[site], atol=1e-12)
    z = d.site_xmat[site].reshape(3, 3)[:, 2]
    np.testing.assert_allclose(tip_p, d.site_xpos[site] + 0.25 * z, atol=1e-12)
    # the hole is below the tool at the home pose, 5 mm under the tip
    np.testing.assert_allclose(desc.hole_entry, tip_p - [0, 0, 0.005], atol=1e-4)


def test_a_description_pickles_and_runs_in_a_subprocess(arm6, tmp_path):
    desc = RobotDescription.from_mjcf(arm6, tool="flange", home="ready", name="six")
    blob = tmp_path / "desc.pkl"
    blob.write_bytes(pickle.dumps(desc))
    code = (
        "import pickle, sys\n"
        "from sim.insertion.env import InsertionEnv\n"
        f"desc = pickle.loads(open({str(blob)!r}, 'rb').read())\n"
        "env = InsertionEnv(desc, 'round', depth=0.08)\n"
        "obs = env.reset()\n"
        "for _ in range(50):\n"
        "    obs = env.step(obs.tcp_pose)\n"
        "print(env.robot, env.stop_reason, float(abs(obs.wrench[:3]).max()))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=300
    )
    name, reason, force = out.stdout.split()
    # holding still in free space: no protective stop, the sensor reads less than the tool's
    # weight after the gravity compensation (0.41 kg, 4 N)
    assert (name, reason) == ("six", "None") and float(force) < 4.0


@pytest.mark.slow
@pytest.mark.parametrize("which", ["arm7", "arm6"])
def test_the_insertion_runs_end_to_end_with_two_jobs(which, request, tmp_path):
    from sim.insertion.experiment import run_insertion_experiment

    path = request.getfixturevalue(which)
    desc = RobotDescription.from_mjcf(path, tool="flange", home="ready", name=which)
    rows = run_insertion_experiment(
        robots_pegs=[(desc, "round"), ("lwr4", "round")],
        library_depths=(0.08, 0.06, 0.04),
        eval_depths=(0.05,),
        ilc_repetitions=0,
        n_jobs=2,
        quiet=True,
        heldout=False,
    )
    mine = [r for r in rows if r["robot"] == which]
    assert {r["method"] for r in mine} == {"lwr", "nearest"}
    for r in mine:  # each has its own library, the tables key it by name
        assert math.isfinite(r["force_rmse_N"]) and r["force_rmse_N"] < 20.0
        assert r["stop_reason"] in ("", "timeout", None) or not r["protective_stop"]
    assert {r["robot"] for r in rows} == {which, "lwr4"}


def test_the_shipped_arms_gains_are_the_rules_or_stated_overrides():
    # the gains the experiments ran with before the rule (sim.insertion.runs, issue 19)
    used = {"lwr4": (3000.0, 600.0, 100.0, 20.0), "ur5": (3000.0, 1500.0, 100.0, 40.0)}
    for name, gains in used.items():
        g = admittance_gains(name)
        assert (g["stiffness"], g["damping"], g["rot_stiffness"], g["rot_damping"]) == gains
    # the LWR-4's come out of the rule; the UR5's rotational damper is an override
    assert admittance_gains("lwr4")["overrides"] == {}
    ur5 = admittance_gains("ur5")
    assert ur5["rule"]["damping"] == 1500.0 and ur5["rule"]["rot_damping"] == 50.0
    assert set(ur5["overrides"]) == {"rot_damping", "reason"}
    # the rule at 1 kHz: the time constant; at 50 Hz: 1.5 x T k_c / 2 with k_c = 1e5 N/m
    assert admittance_gains(get_robot("lwr4").with_(control_rate=50.0))["damping"] == 1500.0


def test_the_cartesian_stiffness_is_what_a_static_push_measures(arm7):
    """K_x = (J K_q^-1 J^T)^-1 against the tool's static deflection under a known force."""
    desc = RobotDescription.from_mjcf(arm7, tool="flange", home="ready")
    rep = cartesian_report(desc)
    from sim.robots.arms import _kin_model, preinsertion_configuration

    m = _kin_model(desc)
    d = mujoco.MjData(m)
    q0 = preinsertion_configuration(desc)
    d.qpos[:7] = q0
    d.ctrl[:7] = q0
    mujoco.mj_forward(m, d)
    tip = m.site("tcp").id

    def settle(force: float) -> np.ndarray:
        for _ in range(3000):  # 3 s: the servo settles (kv / kp = 13 ms)
            d.qfrc_applied[:] = 0
            f = np.array([0.0, 0.0, force])
            mujoco.mj_applyFT(
                m, d, f, np.zeros(3), d.site_xpos[tip], m.site_bodyid[tip], d.qfrc_applied
            )
            mujoco.mj_step(m, d)
        return d.site_xpos[tip].copy()

    force = 20.0  # N along world z at the peg tip
    p0 = settle(0.0)  # under the tool's own weight (not compensated)
    p1 = settle(force)
    # the servo's static deflection (the joints damped but free of other stiffness)
    dz = p1[2] - p0[2]
    assert force / dz == pytest.approx(rep["stiffness_N_per_m"][2], rel=0.05)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"tool": "wrist"}, "tool: no site or body named 'wrist'"),
        ({"tool": "flange", "joints": ["j1", "j3", "j2"]}, "do not form a chain"),
        ({"tool": "flange", "joints": ["j1", "j2", "j3"]}, "at least 6 hinge joints"),
        ({"tool": "flange", "home": "nosuchkey"}, "no keyframe named 'nosuchkey'"),
        ({"tool": "flange", "home": [0, 3.0, 0, 0, 0, 0, 0]}, "j2 = 3.0000 rad is outside"),
        ({"tool": "flange", "home": "ready", "hole_entry": [3.0, 0, 0.1]}, "cannot put the peg"),
        ({"tool": "flange", "home": "ready", "stiffness": 1}, "unknown override 'stiffness'"),
    ],
)
def test_a_broken_arm_is_refused_naming_what_is_missing(arm7, kwargs, message):
    with pytest.raises((ValueError, TypeError), match=message.replace("(", r"\(")):
        RobotDescription.from_mjcf(arm7, **kwargs)


def test_a_missing_mesh_or_file_is_named(arm7, tmp_path):
    with pytest.raises(FileNotFoundError, match="no MJCF file"):
        RobotDescription.from_mjcf(tmp_path / "none.xml", tool="flange")
    broken = tmp_path / "broken.xml"
    broken.write_text(arm7.read_text())  # its meshes/ folder is not beside it
    with pytest.raises(ValueError, match=r"MuJoCo cannot load .*link\.obj"):
        RobotDescription.from_mjcf(broken, tool="flange", home="ready")


def test_asms_names_in_the_file_are_refused(tmp_path):
    path = write_arm(tmp_path, 7, "position")
    text = path.read_text().replace('name="flange"', 'name="tcp"')
    path.write_text(text)
    with pytest.raises(ValueError, match="already has a site named 'tcp'"):
        RobotDescription.from_mjcf(path, tool="tcp", home="ready")


def test_the_torque_arm_without_limits_asks_for_them(tmp_path):
    path = write_arm(tmp_path, 6, "motor")
    path.write_text(path.read_text().replace('ctrllimited="true"', 'ctrllimited="false"'))
    with pytest.raises(ValueError, match="max_torque: the file gives no torque limit"):
        RobotDescription.from_mjcf(path, tool="flange", home="ready")
    desc = RobotDescription.from_mjcf(path, tool="flange", home="ready", max_torque=80.0)
    np.testing.assert_array_equal(desc.max_torque, 80.0)


def test_robot_check_from_the_command_line(arm6, capsys):
    from sim import cli

    assert cli.main(["robot", "check", str(arm6), "--tool", "flange", "--home", "ready"]) == 0
    out = capsys.readouterr().out
    assert "asm's joint servo" in out and "usable: yes" in out
    assert cli.main(["robot", "check", str(arm6), "--tool", "elbow", "--json"]) == 1
    assert "tool: no site or body named 'elbow'" in capsys.readouterr().err
    assert cli.main(["robot", "check", "ur5", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    rep = doc["tables"]["robot"][0]
    assert rep["admittance"]["damping"] == 1500.0 and rep["control_rate_Hz"] == 50.0


def test_insertion_refuses_a_file_without_tool(arm7, capsys):
    from sim import cli

    assert cli.main(["insertion", "--quick", "--robot", str(arm7), "--quiet"]) == 2
    assert "--tool: needed with --robot" in capsys.readouterr().err


def test_the_shipped_arms_are_descriptions_like_any_users():
    for name, desc in ROBOTS.items():
        clone = pickle.loads(pickle.dumps(desc))
        assert clone.name == name and clone.recording == desc.recording
        np.testing.assert_array_equal(clone.home, desc.home)


def test_the_gymnasium_insertion_takes_a_description(arm7):
    from sim.gym.insertion import PegInHoleEnv

    desc = RobotDescription.from_mjcf(arm7, tool="flange", home="ready")
    env = PegInHoleEnv(robot=desc, depth_range=(0.04, 0.06))
    obs, _ = env.reset(seed=0)
    obs2, reward, terminated, _, _ = env.step(np.zeros(env.action_space.shape))
    assert env.sim.robot == desc.name and obs2.shape == obs.shape and np.isfinite(reward)
    assert not terminated


def test_the_gymnasium_push_takes_a_description(arm7):
    from gymnasium.utils.env_checker import check_env

    from sim.gym.pushing import ArmPushEnv

    desc = RobotDescription.from_mjcf(arm7, tool="flange", home="ready")
    env = ArmPushEnv(desc, misplacement=0.05)
    check_env(env, skip_render_check=True)
    env.reset(seed=0)
    total = 0.0
    for _ in range(10):  # hold the taught start: the box does not move, nothing stops
        _, reward, terminated, _, info = env.step(np.zeros(env.action_space.shape))
        total += reward
    assert not terminated and np.isfinite(total) and env.sim.n_joints == 7
    assert info["distance"] == pytest.approx(
        np.hypot(*(info["box_pose"] - info["box_target_pose"])[:2])
    )
