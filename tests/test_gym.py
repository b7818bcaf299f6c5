"""The Gymnasium environments of sim.gym: registration, spaces, seeding, termination, reward."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium", reason="the 'gym' extra is not installed")

from gymnasium.utils import seeding  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402

import sim.gym  # noqa: E402
from sim.gym.reward import ForceProgressReward  # noqa: E402

IDS = ["asm/PegInHole-v0", "asm/PegInHoleUR5-v0", "asm/BaxterPush-v0", "asm/PlanarPush-v0"]
MUJOCO_IDS = IDS[:3]


@pytest.fixture(scope="module")
def gl_problem():
    """None if this process can render offscreen with MuJoCo, else why not (probed safely)."""
    from sim.video import gl_backend

    try:
        gl_backend()  # each candidate is tried in a subprocess first
    except RuntimeError as exc:
        return str(exc)
    return None


def _run(code: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "MPLBACKEND": "Agg", **(env or {})},
    )


# ---------------------------------------------------------------------------- import, ids
def test_import_sim_does_not_need_gymnasium_and_the_error_names_the_extra():
    r = _run(
        """
        import sys
        sys.modules["gymnasium"] = None  # as if not installed
        import sim
        assert "gymnasium" not in [m for m in sys.modules if sys.modules[m] is not None]
        try:
            import sim.gym
        except ImportError as exc:
            print(exc)
        """
    )
    assert r.returncode == 0, r.stderr
    assert 'pip install ".[gym]"' in r.stdout


def test_the_four_ids_are_registered_with_their_time_limits():
    steps = {IDS[0]: 400, IDS[1]: 400, IDS[2]: 300, IDS[3]: 300}
    for env_id in IDS:
        spec = gymnasium.spec(env_id)
        assert spec.max_episode_steps == steps[env_id]
    assert gymnasium.spec(IDS[0]).kwargs == {"robot": "lwr4", "peg": "round"}
    assert gymnasium.spec(IDS[1]).kwargs == {"robot": "ur5", "peg": "round", "material": "wood"}
    assert sim.gym.register_envs() == []  # idempotent


# ---------------------------------------------------------------------------- spaces
def test_insertion_spaces_units_and_bounds():
    env = gymnasium.make("asm/PegInHole-v0")
    a, o = env.action_space, env.observation_space
    assert a.dtype == np.float32 and a.shape == (3,)
    np.testing.assert_allclose(a.high, 0.002)
    np.testing.assert_allclose(a.low, -0.002)
    assert o.dtype == np.float64 and o.shape == (16,)
    np.testing.assert_allclose(o.high[7:13], [150.0] * 3 + [20.0] * 3)  # N, N·m
    np.testing.assert_allclose(o.low[:2], [-0.15, -0.15])  # workspace margin (m)
    assert o.low[2] == pytest.approx(-0.165)  # 16 cm + 5 mm below the entry
    ur5 = gymnasium.make("asm/PegInHoleUR5-v0").unwrapped
    assert ur5.sim.robot == "ur5" and ur5.sim.material == "wood"
    assert ur5.sim.clearance == pytest.approx(0.0012)
    assert ur5.action_period == pytest.approx(ur5.sim.control_dt)  # one 50 Hz tick per action
    rot = gymnasium.make("asm/PegInHole-v0", orientation=True).action_space
    np.testing.assert_allclose(rot.high, [0.002] * 3 + [0.01] * 3, rtol=1e-6)


def test_pushing_spaces():
    planar = gymnasium.make("asm/PlanarPush-v0")
    assert planar.action_space.shape == (3,) and planar.action_space.dtype == np.float32
    np.testing.assert_allclose(planar.action_space.high, 0.02)
    assert planar.observation_space.shape == (14,)
    assert planar.observation_space.dtype == np.float64
    with pytest.raises(ValueError, match="render_mode"), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # gymnasium's own warning about the mode
        gymnasium.make("asm/PlanarPush-v0", render_mode="ansi")


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes(env_id, gl_problem):
    no_render = env_id in MUJOCO_IDS and gl_problem is not None
    env = gymnasium.make(env_id, render_mode=None if no_render else "rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the advice on unbounded / unnormalized boxes
        check_env(env.unwrapped, skip_render_check=no_render)
    env.close()
    if no_render:
        pytest.skip(f"check_env passed without its render check: no offscreen GL ({gl_problem})")


# ---------------------------------------------------------------------------- seeding
def _episode(env, seed, n, rng_seed=7):
    rng = np.random.default_rng(rng_seed)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rewards = []
    for _ in range(n):
        a = rng.uniform(env.action_space.low, env.action_space.high).astype(np.float32)
        obs, r, term, _, _ = env.step(a)
        out.append(obs)
        rewards.append(r)
        if term:
            break
    return np.array(out), np.array(rewards)


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_same_episode(env_id):
    a, b = gymnasium.make(env_id), gymnasium.make(env_id)
    obs_a, r_a = _episode(a, 11, 15)
    obs_b, r_b = _episode(b, 11, 15)
    np.testing.assert_array_equal(obs_a, obs_b)
    np.testing.assert_array_equal(r_a, r_b)
    obs_c, _ = _episode(b, 12, 0)
    assert not np.array_equal(obs_a[0], obs_c[0])  # another seed: another depth / box


def test_a_fixed_hole_reuses_its_scene_and_reseeds_the_initial_offset():
    kw = {"depth_range": (0.08, 0.08), "init_offset_std": 0.001}
    env = gymnasium.make("asm/PegInHole-v0", **kw)
    first, _ = env.reset(seed=5)
    scene = env.unwrapped.sim
    other, _ = env.reset(seed=6)
    again, _ = env.reset(seed=5)
    assert env.unwrapped.sim is scene
    assert abs(first[0] - other[0]) > 1e-6  # a different lateral offset (m)
    np.testing.assert_array_equal(first, again)
    fresh, _ = gymnasium.make("asm/PegInHole-v0", **kw).reset(seed=5)
    np.testing.assert_array_equal(first, fresh)


def test_depth_is_drawn_from_np_random_in_the_paper_range():
    env = gymnasium.make("asm/PegInHole-v0").unwrapped
    depths = []
    for seed in range(4):
        obs, info = env.reset(seed=seed)
        rng, _ = seeding.np_random(seed)
        rng.integers(2**31 - 1)  # the inner environment's seed is drawn first
        assert info["depth"] == pytest.approx(rng.uniform(0.04, 0.16), abs=0, rel=1e-15)
        assert obs[13] == info["depth"]
        depths.append(info["depth"])
    assert len(set(depths)) == 4 and all(0.04 <= d <= 0.16 for d in depths)


# ---------------------------------------------------------------------------- termination
def test_straight_down_succeeds_and_progress_terms_add_up():
    env = gymnasium.make("asm/PegInHole-v0", depth_range=(0.04, 0.04))
    obs, info = env.reset(seed=0)
    assert obs[14] == pytest.approx(-0.005 / 0.04, abs=2e-3)  # 5 mm above the entry
    progress = 0.0
    for k in range(100):  # noqa: B007
        obs, _, term, trunc, info = env.step(np.array([0.0, 0.0, -0.002], np.float32))
        progress += info["reward_terms"]["progress"]
        if term:
            break
    assert term and not trunc and info["success"] and info["stop_reason"] is None
    assert info["insertion_depth"] >= 0.04 - 0.002
    assert info["reward_terms"]["success"] == 1.0
    assert "force_error" not in info["reward_terms"]  # no expected wrench: no force term
    assert progress == pytest.approx(min(info["insertion_depth"] / 0.04, 1.0))
    # 45 mm at 2 mm per 20 ms step, the last steps slowed by the servo lag
    assert 22 <= k <= 30
    with pytest.raises(RuntimeError, match="reset"):
        env.unwrapped.step(np.zeros(3, np.float32))


def test_protective_stop_terminates_with_its_reason():
    env = gymnasium.make(
        "asm/PegInHole-v0", depth_range=(0.08, 0.08), start_height=-0.01, max_force=50.0
    )
    env.reset(seed=0)
    for _ in range(50):  # sideways into the bore's wall
        obs, _, term, _, info = env.step(np.array([0.002, 0.0, 0.0], np.float32))
        if term:
            break
    assert term and not info["success"]
    assert info["stop_reason"].startswith("protective stop: force")
    assert info["reward_terms"]["stop"] == -1.0
    assert env.observation_space.contains(obs)


def test_pushing_success_and_the_box_distance():
    env = gymnasium.make("asm/PlanarPush-v0", success_tolerance=0.5)
    obs, info = env.reset(seed=0)
    d = np.hypot(*(info["box_pose"][:2] - info["box_target_pose"][:2]))
    np.testing.assert_allclose(obs[9:11], info["box_pose"][:2] - info["box_target_pose"][:2])
    assert d == pytest.approx(0.2, abs=0.05)
    _, _, term, _, info = env.step(np.zeros(3, np.float32))
    assert term and info["success"] and info["reward_terms"]["success"] == 1.0


def test_an_initial_state_that_violates_a_limit_ends_the_first_step():
    env = gymnasium.make("asm/PlanarPush-v0", misplacement=-0.05)  # box onto the gripper
    _, info = env.reset(seed=0)
    assert info["stop_reason"].startswith("initial state: the gripper overlaps the box")
    _, reward, term, _, info = env.step(np.zeros(3, np.float32))
    assert term and not info["success"] and info["stop_reason"].startswith("initial state")
    assert reward == pytest.approx(-1.0)  # the stop penalty, nothing moved
    assert info["t"] == 0.0


@pytest.mark.parametrize("env_id", ["asm/BaxterPush-v0", "asm/PlanarPush-v0"])
def test_the_taught_push_as_action_source_reaches_the_target(env_id):
    from sim.pushing.planar_path import tangent_final_wrist_angle

    env = gymnasium.make(env_id)
    inner = env.unwrapped.sim
    n_sub = round(env.unwrapped.action_period / inner.control_dt)  # control ticks per step
    kw = {"final_wrist_angle": tangent_final_wrist_angle()} if "Planar" in env_id else {}
    _, q = inner.default_push_path(**kw)  # joint path at the 1 ms control period
    plan = q[n_sub::n_sub]  # one joint target per 20 ms step
    _, info = env.reset(seed=0)
    for k in range(300):
        a = np.clip(plan[min(k, len(plan) - 1)] - info["target"], -0.02, 0.02)
        _, _, term, trunc, info = env.step(a.astype(np.float32))
        if term or trunc:
            break
    assert term and info["success"] and info["stop_reason"] is None
    assert info["distance"] <= 0.02
    assert 150 <= k <= 200  # the 4 s push is 200 steps; within 2 cm a little earlier


def test_actions_are_validated_and_clipped():
    env = gymnasium.make("asm/PegInHole-v0").unwrapped
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(3, np.float32))
    _, info = env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.zeros(4))
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([np.nan, 0.0, 0.0]))
    before = info["target"].copy()
    _, _, _, _, info = env.step(np.array([1.0, 0.0, -1.0]))  # clipped to +-2 mm
    np.testing.assert_allclose(info["target"][:3] - before[:3], [0.002, 0.0, -0.002])
    with pytest.raises(ValueError, match="action_period"):
        gymnasium.make("asm/PegInHole-v0", action_period=0.0105)
    with pytest.raises(ValueError, match="depth_range"):
        gymnasium.make("asm/PegInHole-v0", depth_range=(0.1, 0.05))


def test_orientation_offsets_rotate_the_reference():
    from asm.quaternion import qexp_rotvec, qmul4

    env = gymnasium.make("asm/PegInHole-v0", orientation=True).unwrapped
    _, info = env.reset(seed=0)
    q0 = info["target"][3:].copy()
    _, _, _, _, info = env.step(np.array([0, 0, 0, 0, 0, 0.01], np.float32))
    want = np.array(qmul4(*qexp_rotvec(0.0, 0.0, np.float32(0.01)), *q0))
    np.testing.assert_allclose(info["target"][3:], want, atol=1e-12)
    np.testing.assert_allclose(info["tcp_pose"][3:], want, atol=2e-3)  # the arm follows


def test_the_time_limit_truncates():
    env = gymnasium.make("asm/PlanarPush-v0", max_episode_steps=3)
    env.reset(seed=0)
    flags = [env.step(np.zeros(3, np.float32))[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]


# ---------------------------------------------------------------------------- reward
def test_reward_known_answers():
    samples = np.zeros((3, 6))
    samples[:, 2] = [0.0, 10.0, 20.0]  # Fz over s = 0, 0.5, 1
    rew = ForceProgressReward(6, samples, profile_duration=2.0, profile_start=1.0)
    assert rew.force_weight == 1.0 and rew.phase(0.5) == 0.0 and rew.phase(5.0) == 1.0
    np.testing.assert_allclose(rew.expected(1.5), [0, 0, 5.0, 0, 0, 0])  # s = 0.25
    w = np.array([0.0, 0.0, 2.0, 0.0, 0.3, 0.0])
    r, terms = rew(1.5, w, 0.1, False, False)
    # e = (0, 0, 3 N, 0, -0.3 N·m x 10, 0): ||e||^2 = 18 N^2; / (10 N)^2
    assert terms["force"] == pytest.approx(-0.18)
    assert terms["force_error"] == pytest.approx(np.sqrt(18.0))
    assert r == pytest.approx(-0.18 + 0.1)
    r, terms = rew(1.5, w, 0.0, True, False)
    assert terms["success"] == 1.0 and r == pytest.approx(-0.18 + 1.0)
    planar = ForceProgressReward(3, lambda s: np.array([1.0, 0.0, 0.1]), 1.0, torque_weight=0)
    assert planar(0.3, np.zeros(3), 0.0, False, True)[1] == {
        "force": pytest.approx(-0.01),
        "progress": 0.0,
        "success": 0.0,
        "stop": -1.0,
        "force_error": pytest.approx(1.0),
    }


def test_reward_errors_name_the_argument():
    with pytest.raises(ValueError, match="force_weight"):
        ForceProgressReward(6, force_weight=1.0)
    with pytest.raises(ValueError, match="profile_duration"):
        ForceProgressReward(6, np.zeros((4, 6)))
    with pytest.raises(ValueError, match="expected_wrench"):
        ForceProgressReward(6, np.zeros((4, 3)), 1.0)
    with pytest.raises(ValueError, match="expected_wrench"):
        ForceProgressReward(3, lambda s: np.zeros(6), 1.0)
    with pytest.raises(ValueError, match="progress_weight"):
        ForceProgressReward(6, progress_weight=-1.0)
    with pytest.raises(ValueError, match="n_channels"):
        ForceProgressReward(4)


# ---------------------------------------------------------------------------- render
@pytest.mark.slow
def test_render_rgb_array_offscreen_without_mujoco_gl():
    # in a fresh interpreter, MUJOCO_GL unset and no screen: the backend is chosen by itself
    r = _run(
        """
        import gymnasium, numpy as np, sim.gym
        for env_id in ("asm/PegInHole-v0", "asm/BaxterPush-v0"):
            env = gymnasium.make(env_id, render_mode="rgb_array", width=64, height=48)
            env.reset(seed=0)
            for _ in range(2):  # a second render in the same process
                img = env.render()
                assert img.shape == (48, 64, 3) and img.dtype == np.uint8, img.shape
                assert img.std() > 5.0  # not a blank frame
            env.close()
        print("rendered")
        """,
        env={"MUJOCO_GL": "", "DISPLAY": "", "WAYLAND_DISPLAY": ""},
    )
    assert r.returncode == 0 or "no offscreen OpenGL backend works" in r.stderr, r.stderr
    if r.returncode != 0:
        pytest.skip(f"no offscreen OpenGL on this machine: {r.stderr.strip().splitlines()[-1]}")
    assert "rendered" in r.stdout


# ---------------------------------------------------------------------------- the example
def readme_example():
    """The README's example: a skill with its sensory model as the baseline policy."""
    import gymnasium
    import numpy as np

    import sim.gym  # noqa: F401  (registers the asm/... ids)
    from asm.skill import Skill
    from sim.insertion.demonstrator import record_library

    # two demonstrations (6 and 10 cm holes); the skill (DMP + LWR-RBF model) at 8 cm
    library = record_library("lwr4", "round", depths=(0.06, 0.10), seed=0)
    skill = Skill.from_library(library, params=[0.08])

    env = gymnasium.make(
        "asm/PegInHole-v0",
        depth_range=(0.08, 0.08),
        expected_wrench=skill.profile,  # the reward tracks the model's expected wrench
        profile_duration=skill.dmp.tau_,
    )
    dt = env.unwrapped.action_period  # 20 ms per step
    plan = skill.dmp.rollout(np.arange(1, 401) * dt)  # the nominal poses, one per step

    _, info = env.reset(seed=0)
    episode_return, errors = 0.0, []
    for k in range(400):
        action = np.clip(plan[k, :3] - info["target"][:3], -0.002, 0.002)  # m
        _, reward, terminated, truncated, info = env.step(action.astype(np.float32))
        episode_return += reward
        errors.append(info["reward_terms"]["force_error"])  # N
        if terminated or truncated:
            break
    return info, episode_return, np.array(errors), skill


def test_readme_example_skill_as_baseline_policy():
    info, episode_return, errors, skill = readme_example()
    assert info["success"] and info["stop_reason"] is None
    assert info["insertion_depth"] == pytest.approx(0.08, abs=0.002)
    # the nominal DMP finishes within its duration (about 2.3 s, 20 ms per step)
    assert info["t"] <= skill.dmp.tau_ + 0.1
    # it tracks the wrench its own sensory model expects to a few newtons
    assert 0.5 < np.mean(errors) < 5.0
    assert np.isfinite(episode_return)
