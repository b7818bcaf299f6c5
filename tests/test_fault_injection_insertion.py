"""Fault injection into InsertionEnv: every injected fault has one exact, documented outcome.

Seeded and small (about 80 faults). Both per-tick implementations are exercised: the NumPy
path (``compiled=False``, also with sub-steps at a slow control rate) and the numba kernels
(``compiled=True``, skipped only where numba is not installed). Faults that could crash the
interpreter -- states poked into ``env.data`` as MuJoCo users do, random-walk commands --
run in a subprocess, so a segmentation fault fails the test instead of killing pytest.
"""

import json
import re
import subprocess
import sys

import numpy as np
import pytest

import sim.insertion.kernels as kernels
from sim.faults import SafetyStop, SimulationFault
from sim.insertion.env import InsertionEnv
from sim.protocol import Environment, Observation

PATHS = [
    False,
    pytest.param(True, marks=pytest.mark.skipif(not kernels.AVAILABLE, reason="no numba")),
]

# ---------------------------------------------------------------- in a subprocess
_POKE_SCRIPT = r"""
import json, sys, warnings
import numpy as np
from sim.faults import SafetyStop, SimulationFault
from sim.insertion.env import InsertionEnv

compiled = sys.argv[1] == "1"
cases = json.loads(sys.argv[2])
env = InsertionEnv(depth=0.04, compiled=compiled)
out = []
for field, where, value in cases:
    obs = env.reset()
    target = obs.tcp_pose.copy()
    arr = getattr(env.data, field)
    if isinstance(where, list):  # [body name, component]
        arr[env.model.body(where[0]).id, where[1]] = value
    else:
        arr.flat[where] = value
    row = {}
    for name, call in (("step", lambda: env.step(target)),
                       ("again", lambda: env.step(target)),
                       ("joints", lambda: env.step_joints(env.q_preinsertion))):
        try:
            call()
            row[name] = ["ok", ""]
        except (SimulationFault, SafetyStop, ValueError) as exc:
            row[name] = [type(exc).__name__, str(exc)]
    row["stop_reason"] = env.stop_reason
    obs = env.reset()  # recovers
    obs = env.step(obs.tcp_pose)
    row["after_reset"] = bool(np.all(np.isfinite(obs.wrench))) and env.stop_reason is None
    out.append(row)
print(json.dumps(out))
"""

#: (field of env.data, flat index or [body, component], value, expected first error)
POKES = [
    ("qpos", 0, float("nan"), r"data\.qpos\[0\] = nan"),
    ("qpos", 3, float("inf"), r"data\.qpos\[3\] = inf"),
    ("qpos", 0, 1e300, r"data\.qpos\[0\] = 1e\+300"),
    ("qpos", 7, float("nan"), r"data\.qpos\[7\] = nan"),  # the fixture's slide joint
    ("qpos", 8, 1e300, r"data\.qpos\[8\] = 1e\+300"),
    ("qpos", 6, 2e10, r"data\.qpos\[6\] = 2"),  # beyond MuJoCo's mjMAXVAL
    ("qvel", 0, float("nan"), r"data\.qvel\[0\] = nan"),
    ("qvel", 2, 1e300, r"data\.qvel\[2\] = 1e\+300"),
    ("qvel", 5, float("-inf"), r"data\.qvel\[5\] = -inf"),
    ("xfrc_applied", ["tool", 0], float("nan"), r"MuJoCo warning"),
    ("xfrc_applied", ["tool", 2], 1e300, r"MuJoCo warning|non-finite|blow-up"),
    ("xfrc_applied", ["tool", 4], float("inf"), r"MuJoCo warning"),
    ("xfrc_applied", ["hole", 0], float("nan"), r"MuJoCo warning"),
    ("qfrc_applied", 0, float("inf"), r"MuJoCo warning"),
    ("qfrc_applied", 7, float("nan"), r"MuJoCo warning"),
    # the arm's servo targets are rewritten by every command: a poked ctrl never reaches
    # the physics, the step succeeds
    ("ctrl", 0, float("nan"), None),
    ("ctrl", 6, 1e300, None),
]


def _run(script: str, *args: str) -> list:
    proc = subprocess.run(
        [sys.executable, "-c", script, *args], capture_output=True, text=True, timeout=600
    )
    assert proc.returncode == 0, f"crashed (rc {proc.returncode}): {proc.stderr[-2000:]}"
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("compiled", PATHS)
def test_poked_states_are_faults_that_latch_and_never_crash(compiled):
    cases = [[f, w, v] for f, w, v, _ in POKES]
    rows = _run(_POKE_SCRIPT, "1" if compiled else "0", json.dumps(cases))
    assert len(rows) == len(POKES)
    for (field, where, value, needle), row in zip(POKES, rows, strict=True):
        what = f"{field}[{where}] = {value}"
        kind, msg = row["step"]
        if needle is None:
            assert row["step"] == ["ok", ""] and row["again"] == ["ok", ""], (what, row)
            assert row["stop_reason"] is None and row["after_reset"], (what, row)
            continue
        assert kind == "SimulationFault", (what, row)
        assert re.search(needle, msg), (what, msg)
        # latched: the next step and a joint command are refused, naming reset()
        for name in ("again", "joints"):
            kind, msg = row[name]
            assert kind == "SimulationFault" and "latched" in msg and "reset()" in msg, row
        assert row["stop_reason"].startswith("simulation fault: "), row
        assert row["after_reset"], (what, row)


_WALK_SCRIPT = r"""
import json, sys
import numpy as np
from sim.faults import SafetyStop, SimulationFault
from sim.insertion.env import InsertionEnv

out = []
for compiled in (False, True) if sys.argv[1] == "1" else (False,):
    env = InsertionEnv(depth=0.04, compiled=compiled, max_force=60.0)
    for seed in range(3):
        rng = np.random.default_rng(seed)
        cmd = env.reset().tcp_pose.copy()
        events = []
        for k in range(400):
            cmd[:3] += rng.normal(0.0, 4e-4, 3)
            if rng.random() < 0.01:
                cmd[:3] += rng.normal(0.0, 0.05, 3)  # a sudden jump
            try:
                env.step(cmd)
            except SafetyStop as exc:
                events.append([k, "SafetyStop", str(exc)])
                cmd = env.reset().tcp_pose.copy()
            except SimulationFault as exc:
                events.append([k, "SimulationFault", str(exc)])
                cmd = env.reset().tcp_pose.copy()
        out.append({"compiled": compiled, "seed": seed, "events": events})
print(json.dumps(out))
"""


def test_random_walk_commands_stop_the_same_way_on_both_paths():
    rows = _run(_WALK_SCRIPT, "1" if kernels.AVAILABLE else "0")
    by_path = {}
    for row in rows:
        by_path.setdefault(row["compiled"], []).append(row["events"])
        for _, kind, _ in row["events"]:
            assert kind == "SafetyStop"  # a protective stop, never a physics fault
    assert sum(len(e) for e in by_path[False]) >= 1  # the jumps do trip the limits
    if kernels.AVAILABLE:  # the kernels stop at the same ticks with the same reasons
        assert by_path[True] == by_path[False]


# ---------------------------------------------------------------- in process
@pytest.fixture(scope="module")
def envs():
    out = {False: InsertionEnv(depth=0.04, compiled=False)}
    if kernels.AVAILABLE:
        out[True] = InsertionEnv(depth=0.04, compiled=True)
    return out


def _state(env):
    d = env.data
    return (
        d.qpos.copy(),
        d.qvel.copy(),
        float(d.time),
        len(env.observations),
        env.q_command,
        env.stop_reason,
    )


def _assert_same_state(a, b):
    for x, y in zip(a, b, strict=True):
        if isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y)
        else:
            assert x == y


_E = np.array([0.55, 0.0, 0.255, 1.0, 0.0, 0.0, 0.0])  # above the LWR-4's default entry

BAD_POSES = [
    (np.r_[np.nan, _E[1:]], "pose_target: expected finite"),
    (np.r_[_E[0], np.inf, _E[2:]], "pose_target: expected finite"),
    (np.r_[_E[:3], np.nan, 0.0, 0.0, 0.0], "pose_target: expected finite"),
    (np.r_[1e300, _E[1:]], "pose_target: expected a position within 10 m"),
    (np.r_[_E[:2], -1e300, _E[3:]], "pose_target: expected a position within 10 m"),
    (np.r_[_E[0], 10.5, _E[2:]], "pose_target: expected a position within 10 m"),
    (np.r_[_E[:3], 2.0, 0.0, 0.0, 0.0], "pose_target: quaternion must have unit norm"),
    (np.zeros(6), r"pose_target: expected shape \(7,\)"),
]


@pytest.mark.parametrize("compiled", PATHS)
@pytest.mark.parametrize("case", range(len(BAD_POSES)))
def test_bad_pose_targets_are_rejected_without_changing_state(envs, compiled, case):
    env = envs[compiled]
    env.reset()
    env.step(_E)
    before = _state(env)
    pose, needle = BAD_POSES[case]
    with pytest.raises(ValueError, match=needle):
        env.step(pose)
    _assert_same_state(before, _state(env))
    env.step(_E)  # and the environment carries on


BAD_JOINTS = [
    (lambda q: np.r_[np.nan, q[1:]], "q_target: expected finite"),
    (lambda q: np.r_[q[:-1], -np.inf], "q_target: expected finite"),
    (lambda q: q[:-1], r"q_target: expected shape \(7,\)"),
]


@pytest.mark.parametrize("compiled", PATHS)
@pytest.mark.parametrize("case", range(len(BAD_JOINTS)))
def test_bad_joint_targets_are_rejected_without_changing_state(envs, compiled, case):
    env = envs[compiled]
    env.reset()
    before = _state(env)
    make, needle = BAD_JOINTS[case]
    with pytest.raises(ValueError, match=needle):
        env.step_joints(make(env.q_preinsertion))
    _assert_same_state(before, _state(env))


BAD_ARGS = [
    ({"control_rate": 1e300}, "control_rate"),
    ({"control_rate": 1e-300}, "control_rate"),
    ({"control_rate": 0.5}, "control_rate"),  # a 2 s period: above MAX_CONTROL_DT
    ({"control_rate": float("nan")}, "control_rate"),
    ({"control_rate": 300.0}, "control_rate"),  # not a divisor of 1000 Hz
    ({"ft_cutoff": 1e300}, "ft_cutoff"),
    ({"depth": 1e300}, "depth"),
    ({"start_height": 1e300}, "start_height"),
    ({"init_offset_std": 1e300}, "init_offset_std"),
    ({"init_tilt_std": float("inf")}, "init_tilt_std"),
    ({"peg_diameter": 1e300}, "peg_diameter"),
    ({"friction": 1e300}, "friction"),
    ({"clearance": 1e300}, "clearance"),
    ({"workspace_margin": 1e300}, "workspace_margin"),
    ({"ik_damping": 1e300}, "ik_damping"),
    ({"hole_entry": [1e300, 0.0, 0.2]}, "hole_entry"),
    ({"max_force": float("nan")}, "max_force"),
    ({"fixture_stiffness": float("inf")}, "fixture_stiffness"),
    ({"seed": -1}, "seed"),
    ({"seed": 1.5}, "seed"),
]


@pytest.mark.parametrize(("kwargs", "name"), BAD_ARGS)
def test_absurd_arguments_are_rejected_at_construction_naming_them(kwargs, name):
    # at construction, before any reset or step: nothing is ever simulated with them
    with pytest.raises(ValueError, match=name):
        InsertionEnv(**{"depth": 0.04, **kwargs})


@pytest.mark.parametrize("seed", [float("nan"), -3, "7"])
def test_a_bad_reset_seed_is_rejected_without_changing_state(envs, seed):
    env = envs[False]
    env.reset()
    env.step(_E)
    before = _state(env)
    with pytest.raises(ValueError, match="seed: expected a non-negative integer"):
        env.reset(seed=seed)
    _assert_same_state(before, _state(env))


@pytest.mark.parametrize("compiled", PATHS)
@pytest.mark.parametrize("seed", [0, 1])
def test_a_peg_started_inside_a_wall_is_reported_by_reset(compiled, seed):
    env = InsertionEnv(
        depth=0.04, start_height=-0.01, init_offset_std=0.03, seed=0, compiled=compiled
    )
    obs = env.reset(seed=seed)
    assert obs.stop_reason is not None and obs.stop_reason.startswith("initial state: ")
    assert "penetrates the fixture" in obs.stop_reason
    assert env.stop_reason == obs.stop_reason
    with pytest.raises(SafetyStop, match="robot is stopped \\(initial state"):
        env.step(obs.tcp_pose)
    env.reset(seed=3)  # this offset leaves the peg in the bore: a clean start
    assert env.stop_reason is None


def _torque_pulse(monkeypatch, env, start, n_steps, force):
    """Apply a lateral force at the F/T sensor's origin for ``n_steps`` physics steps."""
    import mujoco

    real = mujoco.mj_step
    tool = env.model.body("tool").id
    count = {"k": 0}

    def stepping(m, d):
        k = count["k"]
        if start <= k < start + n_steps:
            arm = d.xipos[tool] - d.site_xpos[env.wrench_sensor.site_id]
            f = np.array([force, 0.0, 0.0])
            d.xfrc_applied[tool, :3] = f
            d.xfrc_applied[tool, 3:] = -np.cross(arm, f)  # the force acts at the sensor
        else:
            d.xfrc_applied[tool] = 0.0
        count["k"] = k + 1
        real(m, d)

    monkeypatch.setattr(mujoco, "mj_step", stepping)
    return count


@pytest.mark.parametrize(
    ("control_rate", "compiled"),
    [(1.0, False), (1000.0, False), pytest.param(1000.0, True, marks=PATHS[1].marks)],
)
def test_a_3ms_torque_breach_inside_a_control_period_stops_the_robot(
    monkeypatch, control_rate, compiled
):
    # 400 N at the sensor for 3 ms: the filtered force stays below 150 N, but about the peg
    # tip (0.25 m below) it is a moment above the 20 N m limit, gone again within 0.1 s
    env = InsertionEnv(depth=0.04, control_rate=control_rate, compiled=compiled)
    obs = env.reset()
    count = _torque_pulse(monkeypatch, env, start=500, n_steps=3, force=400.0)
    with pytest.raises(SafetyStop, match="torque") as info:
        for _ in range(round(1.5 / env.control_dt)):  # 1.5 s
            env.step(obs.tcp_pose)
    assert 0.500 <= info.value.time <= 0.530  # during the pulse, not a tick later
    assert count["k"] < 540
    assert env.stop_reason == info.value.reason


@pytest.mark.parametrize("compiled", PATHS)
def test_insertion_env_satisfies_the_environment_protocol(compiled):
    a = InsertionEnv(depth=0.04, compiled=compiled)
    b = InsertionEnv(depth=0.04, compiled=compiled)
    assert isinstance(a, Environment)
    obs = a.reset()
    b.reset()
    assert isinstance(obs, Observation)
    assert a.control_dt == pytest.approx(1e-3) and a.stop_reason is None
    cmd = obs.tcp_pose.copy()
    for _ in range(60):  # down into the chamfer and the bore: contact forces
        cmd[2] -= 2e-4
        o = a.step(cmd)
        assert b.step_fast(cmd) is None
        np.testing.assert_array_equal(b.wrench_now(), o.wrench)
        np.testing.assert_array_equal(b.jacobian_now(), o.jacobian)
    np.testing.assert_array_equal(a.history(), b.history())
    h = a.history()
    assert h.shape == (61, 7)
    np.testing.assert_allclose(h[:, 0], np.arange(61) * 1e-3, atol=1e-12)


def test_a_fault_in_reset_latches_too(monkeypatch):
    import mujoco

    env = InsertionEnv(depth=0.04, compiled=False)
    real = mujoco.mj_step

    def poisoned(m, d):
        real(m, d)
        d.qvel[0] = np.nan  # the physics blows up while settling

    monkeypatch.setattr(mujoco, "mj_step", poisoned)
    with pytest.raises(SimulationFault):
        env.reset()
    monkeypatch.setattr(mujoco, "mj_step", real)
    with pytest.raises(SimulationFault, match="latched"):
        env.step(_E)
    env.reset()
    env.step(_E)


def test_the_workspace_is_checked_inside_a_slow_control_period():
    # a 1 mm workspace box and a 5 mm lateral move streamed at 1 Hz: the tool centre point
    # leaves the box about a fifth into the 1 s period; the stop comes then, not at its end
    env = InsertionEnv(depth=0.04, control_rate=1.0, workspace_margin=0.001)
    cmd = env.reset().tcp_pose.copy()
    cmd[0] += 0.005
    with pytest.raises(SafetyStop, match="workspace") as info:
        env.step(cmd)
    assert 0.1 < info.value.time < 0.5
    assert env.observations[-1].tcp_pose[0] - env.hole_entry_pose[0] == pytest.approx(
        0.001, abs=2e-4
    )


# ---------------------------------------------------------------- the clock (issue 18)
#: a timestep poked into the model: 0, negative and non-finite steps never move time; any
#: other change desynchronises the control period and the F/T filter from the physics
BAD_TIMESTEPS = [0.0, -1e-3, float("nan"), float("inf"), 1e-300, 2e-3]


@pytest.mark.parametrize("compiled", PATHS)
@pytest.mark.parametrize("timestep", BAD_TIMESTEPS)
def test_a_changed_timestep_is_refused_before_stepping_and_latches(envs, compiled, timestep):
    env = envs[compiled]
    env.reset()
    env.step(_E)
    before = _state(env)
    env.model.opt.timestep = timestep
    try:
        with pytest.raises(SimulationFault, match=r"model\.opt\.timestep = .* expected"):
            env.step(_E)
        # refused before the physics step: nothing moved
        _assert_same_state(before[:3], _state(env)[:3])
        with pytest.raises(SimulationFault, match="latched"):
            env.step(_E)
        with pytest.raises(SimulationFault, match="latched"):
            env.step_joints(env.q_preinsertion)
        # reset does not settle the arm with a wrong step either
        with pytest.raises(SimulationFault, match=r"model\.opt\.timestep"):
            env.reset()
    finally:
        env.model.opt.timestep = 1e-3
    env.reset()  # restored: the environment recovers
    assert env.step(_E).t == pytest.approx(1e-3, abs=1e-12)


def test_a_changed_timestep_is_refused_between_the_sub_steps_of_a_slow_rate_too():
    env = InsertionEnv(depth=0.04, control_rate=100.0)
    env.reset()
    env.step(_E)
    env.model.opt.timestep = 0.0
    with pytest.raises(SimulationFault, match=r"model\.opt\.timestep = 0\.0 s"):
        env.step(_E)
    assert env.t == pytest.approx(0.01, abs=1e-12)  # the first period's end, unchanged


@pytest.mark.parametrize("compiled", PATHS)
@pytest.mark.parametrize("time", [float("nan"), float("-inf"), 1e300])
def test_a_loop_waiting_on_time_ends_when_the_clock_is_poked(envs, compiled, time):
    # the hang of the issue: ``t_end = env.t + T; while env.t < t_end: env.step(...)`` with
    # a clock that never moves. NaN and -inf do not move at the first period; 1e300 jumps
    # once (the poke) and then stays (1e300 + 1 ms == 1e300): the period that does not
    # advance the clock raises
    env = envs[compiled]
    env.reset()
    env.step(_E)
    env.data.time = time
    done = []
    with pytest.raises(SimulationFault, match=r"data\.time = .* did not advance"):
        for _ in range(2):
            env.step(_E)
            done.append(env.t)
    assert len(done) == (1 if time == 1e300 else 0)
    with pytest.raises(SimulationFault, match="latched"):
        env.step(_E)
    env.reset()  # mj_resetData puts the clock back
    assert env.step(_E).t == pytest.approx(1e-3, abs=1e-12)


#: wrong types and values of the constructor's arguments -> (exception types, name)
BAD_TYPED_ARGS = [
    ({"robot": ["lwr4"]}, TypeError, "robot"),
    ({"robot": None}, TypeError, "robot"),
    ({"peg": np.array(["round", "square"])}, TypeError, "peg"),
    ({"peg": 1}, TypeError, "peg"),
    ({"material": ["wood"]}, TypeError, "material"),
    ({"ft_filter": 2}, TypeError, "ft_filter"),
    ({"ft_filter": "third_order"}, ValueError, "ft_filter"),
    ({"contact_culling": "no"}, TypeError, "contact_culling"),
    ({"contact_culling": np.array([True, False])}, TypeError, "contact_culling"),
    ({"compiled": "False"}, TypeError, "compiled"),
    ({"compiled": 0}, TypeError, "compiled"),
    ({"ft_cutoff": "15"}, ValueError, "ft_cutoff"),
    ({"ft_cutoff": None}, ValueError, "ft_cutoff"),
    ({"ft_cutoff": True}, ValueError, "ft_cutoff"),
    ({"ft_cutoff": 500.0}, ValueError, "ft_cutoff"),  # the Nyquist rate of 1 ms
    ({"ft_cutoff": np.array([1.0, 2.0])}, ValueError, "ft_cutoff"),
    ({"hole_entry": "x"}, ValueError, "hole_entry"),
    ({"hole_entry": 1j}, ValueError, "hole_entry"),
    ({"hole_entry": [0.5, 0.0, float("nan")]}, ValueError, "hole_entry"),
    ({"max_force": 1e300}, ValueError, "max_force"),  # overflowed the squared screens
    ({"max_torque": 1e300}, ValueError, "max_torque"),
    ({"max_force": "150"}, ValueError, "max_force"),
    ({"fixture_stiffness": 1e300}, ValueError, "fixture_stiffness"),
    ({"depth": None}, ValueError, "depth"),
    ({"clearance": [1e-3]}, ValueError, "clearance"),
    ({"start_height": 1j}, ValueError, "start_height"),
]


@pytest.mark.parametrize(("kwargs", "exc", "name"), BAD_TYPED_ARGS)
def test_wrong_types_at_construction_are_named_not_numpy_errors(kwargs, exc, name):
    with pytest.raises(exc, match=f"^{name}: expected"):
        InsertionEnv(**{"depth": 0.04, **kwargs})


@pytest.mark.parametrize(
    ("field", "value", "exc"),
    [
        ("fixture", ["plates"], TypeError),
        ("teacher", "teacher", ValueError),
        ("plate_material", "steel", ValueError),
        ("fixture_seed", -1, ValueError),
        ("fixture_seed", 1.5, ValueError),
        ("plate_thickness", "2 cm", ValueError),
        ("plate_thickness", 1.0, ValueError),
        ("thickness_tolerance", float("nan"), ValueError),
        ("position_tolerance", 1e300, ValueError),
        ("friction_where", 2.0, ValueError),
        ("grip_stiffness", 1e300, ValueError),
        ("grip_damping_ratio", "0.7", ValueError),
        ("variability", None, ValueError),
    ],
)
def test_physics_options_check_every_field(field, value, exc):
    from sim.insertion.plates import PhysicsOptions

    with pytest.raises(exc, match=f"^{field}: expected"):
        PhysicsOptions(**{field: value})


def test_the_plate_environment_checks_its_clock_too():
    from sim.insertion.plates import make_env

    env = make_env(depth=0.04, physics="lab")
    obs = env.reset()
    env.step(obs.tcp_pose)
    env.model.opt.timestep = float("nan")
    with pytest.raises(SimulationFault, match=r"model\.opt\.timestep = nan s"):
        env.step(obs.tcp_pose)


@pytest.mark.parametrize("timestep", [0.0, float("nan"), 2e-3])
def test_a_scene_with_a_wrong_timestep_is_refused_at_construction(monkeypatch, timestep):
    import sim.insertion.env as env_module

    real = env_module.build_insertion_model

    def wrong_step(*args, **kwargs):
        model, hole = real(*args, **kwargs)
        model.opt.timestep = timestep
        return model, hole

    monkeypatch.setattr(env_module, "build_insertion_model", wrong_step)
    with pytest.raises(ValueError, match=r"model: model\.opt\.timestep = .* expected"):
        InsertionEnv(depth=0.04)


def test_physics_options_from_a_dict_name_an_unknown_field():
    from sim.insertion.plates import PhysicsOptions

    with pytest.raises(
        TypeError, match=r"^physics: unknown PhysicsOptions field\(s\) \['fixtur'\]"
    ):
        PhysicsOptions.coerce({"fixtur": "plates"})
    assert PhysicsOptions.coerce({"fixture": "plates"}).fixture == "plates"


@pytest.mark.parametrize(
    ("call", "exc", "needle"),
    [
        (lambda e: e.inverse_kinematics(_E, tol="x"), ValueError, "tol"),
        (lambda e: e.inverse_kinematics(_E, tol=-1.0), ValueError, "tol"),
        (lambda e: e.inverse_kinematics(_E, tol=float("nan")), ValueError, "tol"),
        (lambda e: e.inverse_kinematics(_E, q_init="x"), ValueError, "q_init"),
        (lambda e: e.recording(params=[1.0, 2.0]), TypeError, "params"),
        (lambda e: e.recording(start=1.5), TypeError, "start"),
        (lambda e: e.recording(start="0"), TypeError, "start"),
    ],
)
def test_the_helpers_name_a_wrong_argument(envs, call, exc, needle):
    env = envs[False]
    env.reset()
    env.step(_E)
    with pytest.raises(exc, match=f"^{needle}: expected"):
        call(env)
