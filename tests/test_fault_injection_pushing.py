"""Fault injection on the two pushing environments: every fault has one exact outcome.

Injected: absurd constructor periods and counts, non-finite / absurd / malformed joint
targets, initial penetration (gripper in the table or the box), pokes into the physics state
(MuJoCo ``data``, pymunk bodies), a coarse control period hiding a breach between ticks, and
seeded random-walk commands. Rejected calls must leave the state unchanged; stops and faults
must latch until ``reset()``. Cases that could crash the interpreter run in a subprocess.
"""

import subprocess
import sys
import textwrap

import numpy as np
import pytest

from sim.faults import SafetyStop, SimulationFault
from sim.protocol import Environment
from sim.pushing import baxter_path, planar_path
from sim.pushing.baxter_env import BaxterPushingEnv
from sim.pushing.planar_env import PlanarPushingEnv

EXACT = {"placement_noise": 0.0, "yaw_noise": 0.0, "wrench_noise": 0.0}


@pytest.fixture(scope="module")
def baxter():
    return BaxterPushingEnv(**EXACT)


@pytest.fixture(scope="module")
def planar():
    return PlanarPushingEnv(**EXACT)


def _env(request, name):
    return request.getfixturevalue(name)


def _state(env):
    """A snapshot of everything a rejected call must leave alone."""
    if isinstance(env, BaxterPushingEnv):
        d = env.data
        return (float(d.time), d.qpos.copy(), d.qvel.copy(), len(env.observations), env.stop_reason)
    return (env._t, tuple(env._q), tuple(env.box_pose), len(env._rows), env.stop_reason)


def _same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        if isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y)
        else:
            assert x == y


# --------------------------------------------------------------------------- constructors
BAXTER_BAD_ARGS = [
    ({"control_dt": 1e300}, "control_dt"),
    ({"control_dt": float("nan")}, "control_dt"),
    ({"control_dt": float("inf")}, "control_dt"),
    ({"control_dt": -0.001}, "control_dt"),
    ({"control_dt": 0.0015}, "control_dt"),
    ({"sensor_tau": 1e300}, "sensor_tau"),
    ({"sensor_tau": float("nan")}, "sensor_tau"),
    ({"sensor_tau": 1e-4}, "sensor_tau"),  # below control_dt / pi
    ({"wrench_noise": float("inf")}, "wrench_noise"),
    ({"misplacement": 1e300}, "misplacement"),
    ({"placement_noise": -1.0}, "placement_noise"),
]

PLANAR_BAD_ARGS = [
    ({"control_dt": 1e300}, "control_dt"),
    ({"control_dt": float("nan")}, "control_dt"),
    ({"control_dt": -1.0}, "control_dt"),
    ({"substeps": 1e300}, "substeps"),
    ({"substeps": 0}, "substeps"),
    ({"substeps": float("nan")}, "substeps"),
    ({"substeps": 2.5}, "substeps"),
    ({"control_dt": 0.05}, "substeps"),  # a 50 ms physics step: needs >= 25 sub-steps
    ({"iterations": 1e300}, "iterations"),
    ({"max_force": float("nan")}, "max_force"),
    ({"box_mass": float("inf")}, "box_mass"),
    ({"wrist_stiffness": (float("nan"), 30.0)}, "wrist_stiffness"),
    ({"sensor_tau": 1e300}, "sensor_tau"),
]


@pytest.mark.parametrize(("kwargs", "name"), BAXTER_BAD_ARGS)
def test_baxter_rejects_absurd_constructor_arguments(kwargs, name):
    with pytest.raises(ValueError, match=name):
        BaxterPushingEnv(**kwargs)


@pytest.mark.parametrize(("kwargs", "name"), PLANAR_BAD_ARGS)
def test_planar_rejects_absurd_constructor_arguments(kwargs, name):
    with pytest.raises(ValueError, match=name):
        PlanarPushingEnv(**kwargs)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: baxter_path.default_push_path(duration=1e300), "duration"),
        (lambda: baxter_path.default_push_path(dt=1e300), "dt"),
        (lambda: planar_path.default_push_path(duration=1e300), "duration"),
        (lambda: planar_path.default_push_path(control_dt=1e300), "control_dt"),
        (lambda: planar_path.default_push_path(duration=float("nan")), "duration"),
    ],
)
def test_taught_paths_reject_absurd_periods(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_both_taught_paths_are_push_paths():
    a = baxter_path.default_push_path()
    b = planar_path.default_push_path()
    assert type(a) is type(b)
    assert a.q.shape[1] == 7 and b.q.shape[1] == 3
    # the planar path's flush-face goal: half a box side ahead of the final face
    face = b.ee_poses[-1]
    np.testing.assert_allclose(
        b.box_goal[:2], face[:2] + 0.04 * np.array([np.cos(face[2]), np.sin(face[2])])
    )


def test_execute_push_rejects_an_absurd_settling_time(planar):
    from asm.dmp import DMP
    from sim.pushing.demonstrator import execute_push

    t, q = planar.default_push_path(duration=0.5)
    with pytest.raises(ValueError, match="settle"):
        execute_push(planar, DMP(n_basis=10).fit(t, q), settle=1e300)


# --------------------------------------------------------------------------- targets
def _bad_targets(n):
    nan = np.full(n, np.nan)
    one_inf = np.zeros(n)
    one_inf[1] = np.inf
    return [
        ("q_target", nan, None),
        ("q_target", one_inf, None),
        ("q_target", -one_inf, None),
        ("q_target", np.full(n, 1e300), None),
        ("q_target", np.full(n, 1e10), None),
        ("q_target", np.zeros(n + 1), None),
        ("q_target", "abc", None),
        ("qd_target", None, nan),
        ("qd_target", None, np.full(n, 1e300)),
        ("qd_target", None, one_inf),
    ]


@pytest.mark.parametrize("case", range(10))
@pytest.mark.parametrize("name", ["baxter", "planar"])
def test_bad_targets_are_rejected_and_change_nothing(request, name, case):
    env = _env(request, name)
    obs = env.reset()
    arg, q_bad, qd_bad = _bad_targets(env.n_joints)[case]
    q = obs.q if q_bad is None else q_bad
    before = _state(env)
    with pytest.raises(ValueError, match=arg):
        env.step(q, qd_bad)
    with pytest.raises(ValueError, match=arg):
        env.step_fast(q, qd_bad)
    _same(before, _state(env))
    assert env.step(obs.q).t == pytest.approx(env.control_dt)  # not latched


# --------------------------------------------------------------------------- initial states
@pytest.mark.parametrize(
    ("make", "text"),
    [
        # the box 3 cm closer: the fingers start 1 cm inside it
        (lambda: BaxterPushingEnv(misplacement=-0.03, **EXACT), "right_gripper_fingers into box"),
        (lambda: PlanarPushingEnv(misplacement=-0.02, **EXACT), "overlaps the box by 10.0 mm"),
    ],
)
def test_reset_reports_a_gripper_inside_the_box(make, text):
    env = make()
    obs = env.reset()
    assert text in obs.stop_reason
    assert env.stop_reason == obs.stop_reason
    with pytest.raises(SafetyStop, match="reset"):
        env.step(obs.q)


def test_reset_reports_the_gripper_below_the_table(baxter):
    q = baxter.q_home.copy()
    q[1] += 0.25  # shoulder down: the fingers 4.7 cm into the table
    obs = baxter.reset(q)
    assert "right_gripper_fingers into table_top" in obs.stop_reason
    with pytest.raises(SafetyStop, match="table_top"):
        baxter.step(q)
    assert baxter.reset().stop_reason is None


def test_execute_push_reports_a_violating_start_without_moving():
    from asm.dmp import DMP
    from sim.pushing.demonstrator import execute_push

    env = PlanarPushingEnv(misplacement=-0.02, **EXACT)
    t, q = env.default_push_path(duration=0.5)
    res = execute_push(env, DMP(n_basis=10).fit(t, q), settle=0.0)
    assert "overlaps the box" in res.stop_reason
    assert res.t.shape == (0,) and res.box_path.shape == (1, 3) and res.recording is None
    with pytest.raises(SafetyStop, match="overlaps"):
        execute_push(env, DMP(n_basis=10).fit(t, q), settle=0.0, catch_stops=False)


# --------------------------------------------------------------------------- state pokes
def _poke_baxter(env, what):
    d = env.data
    if what == "qvel":
        d.qvel[0] = 1e6
    elif what == "box_speed":
        d.joint("box_free").qvel[0] = 1e4
    elif what == "hand_force":
        d.xfrc_applied[env.model.body("right_hand").id, 2] = 1e9
    elif what == "wrist_speed":
        d.qvel[6] = 6.0


BAXTER_POKES = [
    ("qvel", SimulationFault, "joint velocity 1e\\+06 exceeds 1000"),
    ("box_speed", SimulationFault, "joint velocity 1e\\+04 exceeds 1000"),
    ("hand_force", SimulationFault, "physics blow-up"),
    ("wrist_speed", SafetyStop, "right_w2 speed 6.000 rad/s exceeds 4.000"),
]


@pytest.mark.parametrize(("what", "exc", "text"), BAXTER_POKES)
def test_baxter_state_pokes_stop_and_latch(baxter, what, exc, text):
    baxter.reset()
    _poke_baxter(baxter, what)
    with pytest.raises(exc, match=text):
        baxter.step(baxter.q_home)
    baxter.data.xfrc_applied[:] = 0.0
    # latched: the same exception type until reset, without touching the physics
    t = float(baxter.data.time)
    with pytest.raises(exc, match="call reset"):
        baxter.step(baxter.q_home)
    with pytest.raises(exc, match="call reset"):
        baxter.step_fast(baxter.q_home)
    assert float(baxter.data.time) == t
    assert baxter.reset().stop_reason is None
    assert baxter.step(baxter.q_home).stop_reason is None


def _poke_planar(env, what):
    s = env._scene
    if what == "box_speed":
        s.box.velocity = (100.0, 0.0)
    elif what == "box_nan":
        s.box.position = (np.nan, 0.0)
    elif what == "box_force":
        s.box.apply_force_at_local_point((1e9, 0.0), (0.0, 0.0))


PLANAR_POKES = [
    ("box_speed", SimulationFault, "box speed 100 m/s exceeds 3 m/s"),
    ("box_nan", SimulationFault, "non-finite box, arm or wrench state"),
    ("box_force", SimulationFault, "box speed 2e\\+05 m/s"),
]


@pytest.mark.parametrize(("what", "exc", "text"), PLANAR_POKES)
def test_planar_state_pokes_stop_and_latch(planar, what, exc, text):
    obs = planar.reset()
    _poke_planar(planar, what)
    with pytest.raises(exc, match=text):
        planar.step(obs.q)
    n = len(planar.log_array())
    with pytest.raises(exc, match="call reset"):
        planar.step(obs.q)
    with pytest.raises(exc, match="call reset"):
        planar.step_fast(obs.q)
    assert len(planar.log_array()) == n
    assert planar.reset().stop_reason is None
    assert planar.step(obs.q).stop_reason is None


def test_following_error_stop_latches_on_the_planar_env(planar):
    obs = planar.reset()
    with pytest.raises(SafetyStop, match="following error"):
        planar.step(obs.q + 0.5)
    with pytest.raises(SafetyStop, match="following error"):
        planar.step(obs.q)


# --------------------------------------------------------------------------- coarse periods
def test_baxter_coarse_period_cannot_hide_a_speed_breach():
    env = BaxterPushingEnv(control_dt=0.01, sensor_tau=0.0, **EXACT)
    env.reset()
    env.data.qvel[6] = 4.3  # over the 4 rad/s limit; the servo damps it within the tick
    with pytest.raises(SafetyStop, match="right_w2 speed") as info:
        env.step(env.q_home)
    assert info.value.time == pytest.approx(0.001)  # the first of ten sub-steps


def test_planar_coarse_period_cannot_hide_a_force_breach():
    env = PlanarPushingEnv(control_dt=0.01, substeps=10, **EXACT)
    obs = env.reset()
    g = env._scene.grip
    g.position = (g.position.x - 0.05, g.position.y)  # 5 cm spring deflection: 150 N
    with pytest.raises(SafetyStop, match=r"instantaneous force 150.0 N .*sub-step 1 of 10"):
        env.step(obs.q)
    assert env.stop_reason.startswith("instantaneous force")


def test_the_same_deflection_at_the_fine_rate_is_filtered_out():
    env = PlanarPushingEnv(**EXACT)
    obs = env.reset()
    g = env._scene.grip
    g.position = (g.position.x - 0.05, g.position.y)
    for _ in range(50):
        obs = env.step(obs.q)
    assert env.stop_reason is None


# --------------------------------------------------------------------------- random walks
@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("name", ["baxter", "planar"])
def test_random_walk_commands_end_in_a_documented_outcome(request, name, seed):
    env = _env(request, name)
    rng = np.random.default_rng(seed)
    obs = env.reset()
    q = obs.q.copy()
    scale = 0.02 * (seed + 1)
    outcome = None
    for _ in range(150):
        q = q + rng.normal(0.0, scale, env.n_joints)
        try:
            obs = env.step(q)
        except (SafetyStop, SimulationFault) as exc:
            outcome = type(exc)
            break
        assert np.all(np.isfinite(obs.wrench)) and np.all(np.isfinite(obs.q))
    if outcome is None:
        assert env.stop_reason is None
    else:
        assert env.stop_reason
        with pytest.raises(outcome, match="call reset"):
            env.step(q)
    assert env.reset().stop_reason is None


# --------------------------------------------------------------------------- protocol
@pytest.mark.parametrize("name", ["baxter", "planar"])
def test_step_fast_is_step_without_the_observation(request, name):
    env = _env(request, name)
    rng = np.random.default_rng(7)
    obs = env.reset()
    targets = obs.q + np.cumsum(rng.normal(0.0, 1e-3, (200, env.n_joints)), axis=0)
    slow = []
    for q in targets:
        o = env.step(q)
        slow.append((o.wrench.copy(), o.jacobian.copy()))
    h_slow = env.history()
    env.reset()
    for q, (w, J) in zip(targets, slow, strict=True):
        env.step_fast(q)
        np.testing.assert_array_equal(env.wrench_now(), w)
        np.testing.assert_array_equal(env.jacobian_now(), J)
    np.testing.assert_array_equal(env.history(), h_slow)
    assert isinstance(env, Environment)
    assert env.history().shape == (201, 1 + len(env.wrench_names))


# --------------------------------------------------------------------------- subprocess
CRASHY = {
    "baxter_nan_qpos": """
        import numpy as np
        from sim.faults import SimulationFault
        from sim.pushing.baxter_env import BaxterPushingEnv
        env = BaxterPushingEnv()
        env.reset()
        env.data.qpos[0] = np.nan
        for i in range(2):
            try:
                env.step(env.q_home)
                raise SystemExit("no fault")
            except SimulationFault as e:
                assert ("BADQPOS" in str(e)) if i == 0 else ("call reset" in str(e)), e
        assert env.reset().stop_reason is None
        env.step(env.q_home)
    """,
    "baxter_nan_and_inf_forces": """
        import numpy as np
        from sim.faults import SimulationFault
        from sim.pushing.baxter_env import BaxterPushingEnv
        env = BaxterPushingEnv()
        for poke in ("qfrc", "xfrc"):
            env.reset()
            hand = env.model.body("right_hand").id
            if poke == "qfrc":
                env.data.qfrc_applied[:] = np.nan
            else:
                env.data.xfrc_applied[hand, :3] = np.inf
            try:
                for _ in range(5):
                    env.step(env.q_home)
                raise SystemExit("no fault: " + poke)
            except SimulationFault as e:
                assert "BADQACC" in str(e) or "non-finite" in str(e), e
            env.data.qfrc_applied[:] = 0.0
            env.data.xfrc_applied[:] = 0.0
        assert env.reset().stop_reason is None
    """,
    "planar_inf_gripper": """
        import numpy as np
        from sim.faults import SimulationFault
        from sim.pushing.planar_env import PlanarPushingEnv
        env = PlanarPushingEnv()
        obs = env.reset()
        env._scene.grip.velocity = (np.inf, 0.0)
        try:
            env.step(obs.q)
            raise SystemExit("no fault")
        except SimulationFault as e:
            assert "non-finite" in str(e), e
        assert env.reset().stop_reason is None
    """,
}


@pytest.mark.parametrize("case", sorted(CRASHY))
def test_crash_prone_pokes_in_a_subprocess(case):
    proc = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(CRASHY[case])],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]


# --------------------------------------------------------------------------- the clock
BAD_TIMESTEPS = [0.0, -1e-3, float("nan"), float("inf"), 1e-300, 2e-3]


@pytest.mark.parametrize("timestep", BAD_TIMESTEPS)
def test_baxter_refuses_a_changed_timestep_before_stepping_and_latches(baxter, timestep):
    obs = baxter.reset()
    baxter.step(obs.q)
    before = _state(baxter)
    baxter.model.opt.timestep = timestep
    try:
        with pytest.raises(SimulationFault, match=r"model\.opt\.timestep = .* expected"):
            baxter.step(obs.q)
        _same(before[:3], _state(baxter)[:3])  # refused before any physics step
        with pytest.raises(SimulationFault, match="call reset"):
            baxter.step_fast(obs.q)
        baxter.reset()
        with pytest.raises(SimulationFault, match=r"model\.opt\.timestep"):
            baxter.step(obs.q)  # reset does not clear a step that is still wrong
    finally:
        baxter.model.opt.timestep = 1e-3
    baxter.reset()
    assert baxter.step(obs.q).t == pytest.approx(1e-3, abs=1e-12)


@pytest.mark.parametrize("time", [float("nan"), float("-inf"), 1e300])
def test_baxter_raises_when_a_tick_does_not_advance_the_clock(baxter, time):
    # NaN and -inf do not move at the first tick; 1e300 jumps once and then stays
    obs = baxter.reset()
    baxter.step(obs.q)
    baxter.data.time = time
    done = []
    with pytest.raises(SimulationFault, match=r"data\.time = .* did not advance"):
        for _ in range(2):
            baxter.step(obs.q)
            done.append(baxter.data.time)
    assert len(done) == (1 if time == 1e300 else 0)
    with pytest.raises(SimulationFault, match="call reset"):
        baxter.step(obs.q)
    assert baxter.reset().t == 0.0


def test_baxter_refuses_a_scene_without_a_valid_timestep_at_construction(monkeypatch):
    import sim.pushing.baxter_env as baxter_env
    from sim.pushing.series_elastic import load_scene

    def zero_step(physics):
        model = load_scene(physics)
        model.opt.timestep = 0.0
        return model

    monkeypatch.setattr(baxter_env, "load_scene", zero_step)
    with pytest.raises(ValueError, match=r"model: model\.opt\.timestep = 0\.0 s"):
        BaxterPushingEnv()


@pytest.mark.parametrize(("name", "value"), [("control_dt", 0.0), ("control_dt", 2e-3),
                                             ("substeps", 0), ("substeps", 2)])  # fmt: skip
def test_the_planar_clock_is_read_only(planar, name, value):
    obs = planar.reset()
    planar.step(obs.q)
    with pytest.raises(AttributeError, match=f"^{name}: .*fixed at construction"):
        setattr(planar, name, value)
    assert planar.control_dt == 1e-3 and planar.substeps == 1
    assert planar.step(obs.q).t == pytest.approx(2e-3, abs=1e-12)  # the clock still moves


@pytest.mark.parametrize("time", [float("nan"), float("-inf"), float("inf"), 1e300])
def test_planar_raises_when_a_tick_does_not_advance_the_clock(planar, time):
    obs = planar.reset()
    planar.step(obs.q)
    planar._t = time  # a clock that cannot move (the env's own time is private)
    with pytest.raises(SimulationFault, match="did not advance"):
        planar.step(obs.q)
    with pytest.raises(SimulationFault, match="call reset"):
        planar.step(obs.q)
    assert planar.reset().t == 0.0


# --------------------------------------------------------------------------- argument types
BAXTER_BAD_TYPES = [
    ({"misplacement": "5 cm"}, ValueError, "misplacement"),
    ({"misplacement": None}, ValueError, "misplacement"),
    ({"misplacement": [0.0, 0.1]}, ValueError, "misplacement"),
    ({"box_yaw": 1e300}, ValueError, "box_yaw"),
    ({"box_yaw": 1j}, ValueError, "box_yaw"),
    ({"wrench_noise": 1e300}, ValueError, "wrench_noise"),
    ({"wrench_noise": True}, ValueError, "wrench_noise"),
    ({"placement_noise": 1e300}, ValueError, "placement_noise"),
    ({"yaw_noise": np.array([0.1, 0.2])}, ValueError, "yaw_noise"),
    ({"sensor_tau": object()}, ValueError, "sensor_tau"),
    ({"seed": "x"}, ValueError, "seed"),
    ({"seed": -1}, ValueError, "seed"),
    ({"seed": 1.5}, ValueError, "seed"),
    ({"wrench_source": ["joint_torque"]}, TypeError, "wrench_source"),
    ({"compensation": np.array(["gravity"])}, TypeError, "compensation"),
    ({"with_box": "no"}, TypeError, "with_box"),
    ({"with_box": np.array([True, False])}, TypeError, "with_box"),
    ({"safety": 150.0}, TypeError, "safety"),
    ({"control_dt": "1 ms"}, ValueError, "control_dt"),
]

PLANAR_BAD_TYPES = [
    ({"misplacement": "x"}, ValueError, "misplacement"),
    ({"box_yaw": None}, ValueError, "box_yaw"),
    ({"seed": None}, ValueError, "seed"),
    ({"seed": 2.0}, ValueError, "seed"),
    ({"box_mass": 1e300}, ValueError, "box_mass"),
    ({"box_side": [0.08]}, ValueError, "box_side"),
    ({"mu_table": 1j}, ValueError, "mu_table"),
    ({"mu_contact": -0.1}, ValueError, "mu_contact"),
    ({"gripper_width": 1e300}, ValueError, "gripper_width"),
    ({"servo_gain": 1e300}, ValueError, "servo_gain"),
    ({"servo_gain": True}, ValueError, "servo_gain"),
    ({"max_force": 1e300}, ValueError, "max_force"),
    ({"max_tracking_error": "0.3"}, ValueError, "max_tracking_error"),
    ({"max_penetration": 1e300}, ValueError, "max_penetration"),
    ({"max_box_speed": None}, ValueError, "max_box_speed"),
    ({"gripper_mass": np.array([0.5, 0.5])}, ValueError, "gripper_mass"),
    ({"gripper_inertia": object()}, ValueError, "gripper_inertia"),
    ({"wrist_stiffness": 3000.0}, ValueError, "wrist_stiffness"),
    ({"wrist_stiffness": "stiff"}, ValueError, "wrist_stiffness"),
    ({"wrist_stiffness": (3000.0, 30.0, 1.0)}, ValueError, "wrist_stiffness"),
    ({"wrist_stiffness": (1e300, 30.0)}, ValueError, "wrist_stiffness"),
    ({"support": 1}, TypeError, "support"),
    ({"substeps": "2"}, ValueError, "substeps"),
    ({"substeps": True}, ValueError, "substeps"),
    ({"iterations": 10.0}, ValueError, "iterations"),
    ({"arm": "planar"}, TypeError, "arm"),
    ({"q_home": "x"}, ValueError, "q_home"),
    ({"q_home": [0.0, 0.0]}, ValueError, "q_home"),
    ({"q_home": [3.0, 0.0, 0.0]}, ValueError, "q_home"),  # beyond the shoulder's 2.6 rad
]


@pytest.mark.parametrize(("kwargs", "exc", "name"), BAXTER_BAD_TYPES)
def test_baxter_names_a_wrong_constructor_argument(kwargs, exc, name):
    with pytest.raises(exc, match=f"^{name}: expected"):
        BaxterPushingEnv(**kwargs)


@pytest.mark.parametrize(("kwargs", "exc", "name"), PLANAR_BAD_TYPES)
def test_planar_names_a_wrong_constructor_argument(kwargs, exc, name):
    with pytest.raises(exc, match=f"^{name}: "):
        PlanarPushingEnv(**kwargs)


@pytest.mark.parametrize(
    ("field", "value"),
    [("lengths", (0.4, "x", 0.1)), ("lengths", 0.4), ("hand_offset", None),
     ("max_speed", (1.5, 1.5, 0.0)), ("joint_lower", (3.0, -2.6, -3.0))],
)  # fmt: skip
def test_the_planar_arm_checks_its_fields(field, value):
    from sim.pushing.planar_arm import PlanarArm

    with pytest.raises(ValueError, match=field):
        PlanarArm(**{field: value})


@pytest.mark.parametrize("name", ["baxter", "planar"])
@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [({"q0": "x"}, "q0"), ({"q0": [0.0, 1.0]}, "q0"), ({"seed": "x"}, "seed"),
     ({"seed": -1}, "seed"), ({"seed": 0.5}, "seed")],
)  # fmt: skip
def test_reset_names_a_wrong_argument_and_changes_nothing(request, name, kwargs, needle):
    env = _env(request, name)
    obs = env.reset()
    env.step(obs.q)
    before = _state(env)
    with pytest.raises(ValueError, match=f"^{needle}: "):
        env.reset(**kwargs)
    _same(before, _state(env))


def test_as_built_parameters_name_a_wrong_type():
    from sim.pushing.series_elastic import AsBuilt

    with pytest.raises(ValueError, match=r"^rated_deflection: expected"):
        AsBuilt(rated_deflection="0.1")
    with pytest.raises(ValueError, match=r"^mu_table: expected"):
        AsBuilt(mu_table=None)


@pytest.mark.parametrize(
    ("field", "value"),
    [("shift", "x"), ("shift", (0.0, "a")), ("shift", (2.0, 0.0)), ("cell_mass", None),
     ("cell_mass", 1e300), ("n_x", 2.5), ("n_y", "5")],
)  # fmt: skip
def test_the_battery_layout_names_a_wrong_field(field, value):
    from sim.pushing.box import BatteryLayout

    with pytest.raises(ValueError, match=f"^{field}: expected"):
        BatteryLayout(**{field: value})


@pytest.mark.parametrize(
    ("call", "exc", "needle"),
    [
        (lambda e: e.fk("x"), ValueError, "q"),
        (lambda e: e.fk(0.3), ValueError, "q"),
        (lambda e: e.fk([0.0, 1.0]), ValueError, "q"),
        (lambda e: e.fk([0.0, np.nan, 0.0]), ValueError, "q"),
        (lambda e: e.arm.jacobian([[0.0, 0.1, 0.2]]), ValueError, "q"),
        (lambda e: e.ik("x"), ValueError, "pose"),
        (lambda e: e.ik([0.5, 0.0, 0.0], elbow=True), ValueError, "elbow"),
        (lambda e: e.default_push_path(final_wrist_angle="0.7"), ValueError, "final_wrist_angle"),
        (lambda e: e.default_push_path(final_wrist_angle=1e300), ValueError, "final_wrist_angle"),
    ],
)
def test_the_planar_helpers_name_a_wrong_argument(planar, call, exc, needle):
    with pytest.raises(exc, match=f"^{needle}: expected"):
        call(planar)


@pytest.mark.parametrize("value", ["0.45", None, [0.45], float("nan")])
def test_the_baxter_taught_path_names_a_wrong_wrist_angle(value):
    with pytest.raises(ValueError, match=r"^final_wrist_angle: expected"):
        baxter_path.default_push_path(final_wrist_angle=value)


def test_make_env_names_a_wrong_environment_name():
    from sim.pushing.demonstrator import make_env

    with pytest.raises(TypeError, match=r"^env: expected"):
        make_env(np.array(["planar", "baxter"]))
    with pytest.raises(ValueError, match=r"^env: expected"):
        make_env("mujoco")


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"box_side": 1e-300}, "box_side"),  # was an AssertionError from pymunk at reset
        ({"box_mass": 1e-300}, "box_mass"),  # was a non-finite state at the first tick
        ({"gripper_depth": 0.0}, "gripper_depth"),
        ({"gripper_mass": 1e-300}, "gripper_mass"),
        # a wrist spring the physics step cannot integrate: omega h = 1.41, 1.73 (> 1)
        ({"wrist_stiffness": (1e6, 30.0)}, "wrist_stiffness: the wrist spring 1e\\+06"),
        ({"gripper_inertia": 1e-5}, "wrist_stiffness: .* on gripper_inertia 1e-05"),
        (
            {"wrist_stiffness": (4e5, 30.0), "control_dt": 0.002},
            "wrist_stiffness: .*omega h = 1.79",
        ),
    ],
)
def test_planar_refuses_bodies_and_springs_the_physics_cannot_step(kwargs, needle):
    with pytest.raises(ValueError, match=f"^{needle}"):
        PlanarPushingEnv(**kwargs)


def test_a_stiff_wrist_with_enough_substeps_is_accepted_and_pushes():
    # the same 4e5 N/m spring at 2 ms is refused above; with 4 sub-steps omega h = 0.45
    env = PlanarPushingEnv(wrist_stiffness=(4e5, 30.0), control_dt=0.002, substeps=4, **EXACT)
    obs = env.reset()
    for _ in range(20):
        obs = env.step(obs.q)
    assert obs.t == pytest.approx(0.04, abs=1e-12) and env.stop_reason is None
