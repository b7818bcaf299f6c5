"""The pushing experiment on arms asm does not ship (issue 21, item 4): MujocoPushingEnv.

The 7-joint arm with position actuators and the 6-joint arm with torque motors of
``tests/_foreign_arms.py`` push the 5 kg box along Baxter's taught arc, at Baxter's push
height, with a closed-gripper block attached at their tool frame; the demonstrations, the
force model and the executions with Girgin and Ugur's joint-space coupling run end to end
with two jobs. The criteria mirror Baxter's and the planar arm's tests
(``test_pushing_env.py``, ``test_pushing_experiment.py``).
"""

from __future__ import annotations

import hashlib
import json

import jsonschema
import mujoco
import numpy as np
import pytest
from _foreign_arms import write_arm

from sim.cli.json_schema import SCHEMAS
from sim.pushing import experiment as P
from sim.pushing.baxter_scene import BOX_MASS, EE_HEIGHT
from sim.pushing.demonstrator import build_pushing_skill, make_env
from sim.pushing.mujoco_env import MujocoPushingEnv
from sim.pushing.tables import CONDITIONS
from sim.robots.arms import RobotDescription

EXACT = {"wrench_noise": 0.0, "placement_noise": 0.0, "yaw_noise": 0.0}


@pytest.fixture(scope="module")
def arms(tmp_path_factory):
    out = {}
    for n, drive in ((7, "position"), (6, "motor")):
        path = write_arm(tmp_path_factory.mktemp(f"arm{n}"), n_joints=n, drive=drive)
        digest = hashlib.sha256(path.read_bytes()).hexdigest()
        out[n] = (RobotDescription.from_mjcf(path, tool="flange", home="ready"), path, digest)
    return out


@pytest.mark.parametrize("n", [7, 6])
def test_scene_puts_the_table_below_the_home_pose_and_the_block_at_the_tool(arms, n):
    desc, path, digest = arms[n]
    env = MujocoPushingEnv(desc, **EXACT)
    m, d = env.model, env.data
    assert env.n_joints == n and env.stop_reason is None
    # the tool frame at the home pose lies along +x from the base; the table's top is the
    # push height below the end effector there (9.5 cm below the tool frame, pointing down)
    at_home = mujoco.MjData(m)
    at_home.qpos[:n] = desc.home
    mujoco.mj_kinematics(m, at_home)
    tool = at_home.site("flange").xpos
    assert abs(tool[1]) < 1e-9 and tool[0] > 0.3
    assert tool[2] - 0.095 - env.scene.table_top == pytest.approx(EE_HEIGHT)
    assert env.fk(env.q_home)[2] - env.scene.table_top == pytest.approx(EE_HEIGHT, abs=1e-4)
    top = m.geom("push_table_top")
    assert d.geom_xpos[top.id][2] + top.size[2] == pytest.approx(env.scene.table_top)
    assert m.body_subtreemass[m.body("box").id] == pytest.approx(BOX_MASS)
    # the block hangs below the tool frame (the file's flange site), the ee site 9.5 cm out
    flange = d.site("flange")
    ee = d.site("push_ee")
    axis = flange.xmat.reshape(3, 3)[:, 2]
    np.testing.assert_allclose(ee.xpos - flange.xpos, 0.095 * axis, atol=1e-9)
    assert axis[2] < -0.99  # pointing down at the push's start
    # only the block, the table and the box collide; the arm's own geoms are visual
    colliding = {
        m.geom(i).name for i in range(m.ngeom) if m.geom_contype[i] or m.geom_conaffinity[i]
    }
    assert colliding == {"push_gripper_base", "push_fingers", "push_table_top", "box_geom"}
    # the user's file is never edited
    assert hashlib.sha256(path.read_bytes()).hexdigest() == digest


@pytest.mark.parametrize("n", [7, 6])
@pytest.mark.parametrize(
    ("source", "compensation"),
    [("joint_torque", "gravity"), ("joint_torque", "dynamics"), ("wrist_sensor", "gravity")],
)
def test_known_external_force_is_recovered(arms, n, source, compensation):
    """As on Baxter: a force and moment held on the block read back from either source."""
    env = MujocoPushingEnv(
        arms[n][0], wrench_source=source, compensation=compensation, sensor_tau=0.0, **EXACT
    )
    obs = env.reset()
    np.testing.assert_allclose(obs.wrench, 0.0, atol=1e-6)
    m, d = env.model, env.data
    hand = m.body("push_tool").id
    F = np.array([6.0, -12.0, 4.0])
    M = np.array([0.3, -0.2, 0.4])
    for _ in range(600):
        p, c = d.site("push_ee").xpos, d.xipos[hand]
        d.xfrc_applied[hand, :3] = F
        d.xfrc_applied[hand, 3:] = M + np.cross(p - c, F)  # pure force F at the ee site
        obs = env.step(env.q_home)
    d.xfrc_applied[hand] = 0
    np.testing.assert_allclose(obs.wrench[:3], F, atol=0.02)
    np.testing.assert_allclose(obs.wrench[3:], M, atol=0.005)


@pytest.mark.parametrize("n", [7, 6])
def test_taught_push_moves_the_box_to_the_target(arms, n):
    """As Baxter's test: the box follows the taught arc to the target, pushed against the path."""
    env = MujocoPushingEnv(arms[n][0])
    t, q = env.default_push_path()
    np.testing.assert_allclose(q[0], env.q_home, atol=1e-9)
    qd = np.gradient(q, t, axis=0)
    env.reset()
    contact = []
    for k in range(len(t)):
        obs = env.step(q[k], qd[k])
        contact.append(obs.contact)
    assert env.stop_reason is None
    err = np.linalg.norm(obs.box_pose[:2] - env.box_target_pose[:2])
    assert err < 0.03
    assert np.linalg.norm(obs.box_pose[:2] - env.box_start_pose[:2]) > 0.2
    assert np.mean(contact[-1000:]) > 0.9
    push_dir = env.box_target_pose[:2] - env.box_start_pose[:2]
    push_dir /= np.linalg.norm(push_dir)
    assert env.wrench_history[len(t) // 2][:2] @ push_dir < -5.0


@pytest.mark.parametrize("n", [7, 6])
def test_the_coupling_brings_the_misplaced_box_closer_on_any_arm(arms, n):
    """Girgin and Ugur, Table I, end to end with two jobs, in the setting closest to the
    paper on Baxter (damped pseudo-inverse on Fx alone, 3x the calibrated gain)."""
    kw = {"robot": arms[n][0]}
    skill = build_pushing_skill("mujoco", env_kwargs=kw)
    assert skill.dmp.start_.shape == (n,) and skill.channels == ("Fx", "Fy", "Mz")
    K1 = 3 * P.calibrated_gain(skill, "mujoco", mapping="damped_pinv", env_kwargs=kw)
    rows, results = P.run_conditions(
        skill, "mujoco", runs=2, K1=K1, K2=[1.0, 0.0, 0.0], mapping="damped_pinv",
        env_kwargs=kw, n_jobs=2,
    )  # fmt: skip
    assert [r["stop_reason"] for r in rows] == [""] * 8
    err = {
        c: np.mean([r["final_pos_error_m"] for r in rows if r["condition"] == c])
        for c, *_ in CONDITIONS
    }
    # the box moved toward the goal in every run
    for runs in results.values():
        for res in runs:
            d0 = np.hypot(*(res.box_path[0, :2] - skill.target[:2]))
            assert d0 - np.hypot(*(res.box_final[:2] - skill.target[:2])) > 0.08
    assert err["Default-No-Force"] < 0.02
    assert err["Misplaced-No-Force"] > 0.03  # without coupling the late gripper misses
    assert err["Misplaced-With-Force"] < 0.75 * err["Misplaced-No-Force"]
    assert err["Default-With-Force"] < err["Default-No-Force"] + 0.005


def test_pushing_command_line_with_an_arm_file(arms, tmp_path, capsys):
    from sim.cli import main

    desc, path, _ = arms[6]
    argv = ["pushing", "--env", "mujoco", "--robot", str(path), "--tool", "flange"]
    out = tmp_path / "out"
    code = main([*argv, "--home", "ready", "--quick", "--jobs", "2", "--json", "--out", str(out)])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    jsonschema.validate(doc, SCHEMAS["pushing"])
    assert [r["condition"] for r in doc["tables"]["rows"]] == [c for c, *_ in CONDITIONS]
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["robots"][0]["joint_names"] == list(desc.joint_names)
    assert (out / "pushing_table.csv").exists()
    assert main([*argv[:3], "--quick", "--json"]) == 2  # --env mujoco needs --robot
    assert "needs one arm file" in capsys.readouterr().err
    assert main(["pushing", "--robot", str(path), "--quick", "--json"]) == 2
    assert "applies to --env mujoco" in capsys.readouterr().err


def test_bad_arguments_are_named(arms):
    with pytest.raises(TypeError, match="robot"):
        MujocoPushingEnv("lwr4")
    with pytest.raises(ValueError, match="robot"):
        make_env("mujoco")
    with pytest.raises(ValueError, match="robot"):
        P.run_pushing_experiment("mujoco", quick=True, out=None)
    with pytest.raises(ValueError, match="robot"):
        P.run_pushing_experiment("baxter", robot=arms[7][0], quick=True, out=None)
    from sim.robots.arms import get_robot

    with pytest.raises(ValueError, match="insertion tool"):
        MujocoPushingEnv(get_robot("lwr4"))


def test_a_file_using_a_name_of_the_scene_is_refused(arms, tmp_path):
    _, path, _ = arms[7]
    spec = mujoco.MjSpec.from_file(str(path))
    spec.worldbody.add_body(name="box", pos=[2.0, 0.0, 0.0])
    (tmp_path / "meshes").symlink_to(path.parent / "meshes")
    clash = tmp_path / "arm.xml"
    clash.write_text(spec.to_xml())
    desc = RobotDescription.from_mjcf(clash, tool="flange", home="ready")
    with pytest.raises(ValueError, match="a body named 'box'"):
        MujocoPushingEnv(desc)
