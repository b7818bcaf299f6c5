"""The control-loop kernels of :mod:`asm._control_kernels`, through the public classes.

The DMP's and the admittance law's steps are checked against closed forms (a DMP without
forcing term is a critically damped linear system; the first-order admittance's step
response), the kernels that take plain arrays against their own Python source (``py_func``),
and a whole closed-loop scenario of the public classes run in a subprocess with
``ASM_NO_NUMBA=1`` (the un-jitted path) against the same scenario in this process. The fused
control period is tested in ``tests/test_control.py``.
"""

from __future__ import annotations

import copy
import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from asm import _control_kernels as ck
from asm.admittance import AdmittanceAdapter, apply_offsets
from asm.control import AdmittanceLoop
from asm.dmp import DMP, CartesianDMP
from asm.lwr_rbf import rbf_profile
from asm.quaternion import qexp, qmul, rotation_error

needs_numba = pytest.mark.skipif(not ck.AVAILABLE, reason="numba not installed or disabled")


def _demo_dmp(**kw) -> CartesianDMP:
    t = np.linspace(0.0, 2.0, 201)
    p = np.stack([0.1 * np.sin(t), 0.05 * t, 0.2 - 0.03 * t**2], axis=1)
    q = qexp(0.5 * np.stack([0.3 * np.sin(t), 0.2 * t, -0.1 * t], axis=1))
    return CartesianDMP(n_basis=30, **kw).fit(t, np.hstack([p, q]))


def _run_both(kernel, args, mutable):
    """Call the compiled kernel and its Python source on copies; return both (result, args)."""
    out = []
    for fn in (kernel, kernel.py_func):
        a = [x.copy() if i in mutable else x for i, x in enumerate(args)]
        out.append((fn(*a), a))
    return out


# ----------------------------------------------------------------- compiled vs Python

#: The joint scenarios (800 steps) compare a compiled kernel with NumPy: the same products, but
#: NumPy's SIMD exp and the compiled exp may differ by an ulp on one CPU and agree on another.
#: Bit-equality held where these tests were written; an AMD EPYC gives 3.3e-12 relative and
#: 1.1e-13 absolute (on values up to 19 rad/s^2) after 800 steps. The tolerance is 30 x and 90 x
#: that, and still far below what a robot resolves (a joint encoder: about 1e-5 rad). The
#: sequences recorded from the former implementation are compared at the same tolerance.
ACROSS_CPUS = {"rtol": 1e-10, "atol": 1e-11}


def _joint_dmp(n_dims: int = 7, **kw) -> DMP:
    t = np.linspace(0.0, 1.0, 201)
    mj = 10 * t**3 - 15 * t**4 + 6 * t**5
    k = np.arange(1, n_dims + 1)
    y = 0.3 * k * mj[:, None] + 0.1 * np.sin(np.pi * t)[:, None] ** 2 * np.cos(k * t[:, None])
    return DMP(n_basis=30, **kw).fit(t, y)


@pytest.mark.parametrize("bad", [math.nan, math.inf, "overflow"])
def test_joint_dmp_refuses_a_non_finite_coupling_before_any_change(bad):
    d = _joint_dmp()
    d.reset()
    d.step(2e-3, coupling=np.full(7, 0.2))
    zeta = np.full(7, 1e308) if bad == "overflow" else np.full(7, 0.1)
    if bad != "overflow":
        zeta[3] = bad  # finite entries whose sum overflows are refused too (as before)
    twin = copy.deepcopy(d)
    with pytest.raises(ValueError, match=r"coupling: expected finite values \(found NaN or inf"):
        d.step(2e-3, coupling=zeta)
    assert (d.phase, d.time) == (twin.phase, twin.time)
    for _ in range(5):  # nothing observable changed: the next steps are the twin's
        for g, w in zip(d.step(2e-3), twin.step(2e-3), strict=True):
            np.testing.assert_array_equal(g, w)


@needs_numba
def test_apply_offsets_and_profile_compiled_equal_python():
    pose = np.concatenate([[0.1, -0.2, 0.3], qexp(np.array([0.3, 0.1, -0.2]))])
    args = [pose, np.array([0.01, 0.0, -0.02]), np.array([0.05, -0.1, 0.2]), np.empty(7)]
    (_, a), (_, b) = _run_both(ck.apply_offsets, args, mutable={3})
    np.testing.assert_allclose(a[3], b[3], rtol=1e-15, atol=1e-16)
    rng = np.random.default_rng(2)
    c = np.linspace(1.0, 0.01, 20)
    VA = np.column_stack([rng.normal(size=(20, 6)), np.ones(20)])
    args = [0.37, -math.log(100.0), c, -np.full(20, 150.0), VA, np.empty(6)]
    (_, a), (_, b) = _run_both(ck.rbf_profile_at, args, mutable={5})
    np.testing.assert_allclose(a[5], b[5], rtol=1e-13)


# ----------------------------------------------------------------- known answers


def test_apply_offsets_closed_form():
    q = qexp(np.array([0.0, 0.0, 0.25]))  # 0.5 rad about z
    pose = np.concatenate([[1.0, 2.0, 3.0], q])
    out = apply_offsets(pose, [0.1, 0.0, -0.1], [0.0, 0.0, 0.5])  # another 0.5 rad about z
    np.testing.assert_allclose(out[:3], [1.1, 2.0, 2.9], atol=1e-15)
    np.testing.assert_allclose(out[3:], [math.cos(0.5), 0.0, 0.0, math.sin(0.5)], atol=1e-15)
    with pytest.raises(ValueError, match="drot"):
        apply_offsets(pose, [0.0, 0.0, 0.0], [0.0, 0.0])


def test_admittance_first_order_step_response_closed_form():
    # d x' + k x = sigma e: x(t) = sigma e / k (1 - exp(-k t / d)) at the samples (exact ZOH)
    k, d, e, dt = 2000.0, 200.0, 3.0, 1e-3
    ad = AdmittanceAdapter(stiffness=k, damping=d, wrench_on="environment", max_offset=1.0)
    for n in range(1, 101):
        dp, _ = ad.step(dt, [e, 0.0, 0.0], [0.0, 0.0, 0.0])
        assert dp[0] == pytest.approx(e / k * (1.0 - math.exp(-k * n * dt / d)), rel=1e-12)


def test_admittance_rotation_and_saturation():
    q = qexp(np.array([0.0, 0.0, math.pi / 4]))  # tool x -> world y
    ad = AdmittanceAdapter(stiffness=1e3, damping=1.0, wrench_on="environment", max_offset=0.01)
    dp, _ = ad.step(1.0, [5.0, 0.0, 0.0], [0.0, 0.0, 0.0], q)  # settles at e / k = 5 mm
    np.testing.assert_allclose(dp, [0.0, 0.005, 0.0], atol=1e-12)
    dp, _ = ad.step(1.0, [50.0, 0.0, 0.0], [0.0, 0.0, 0.0], q)  # 50 mm > 10 mm: saturated
    np.testing.assert_allclose(dp, [0.0, 0.01, 0.0], atol=1e-12)
    assert ad.n_saturated_ == 1
    before = (ad.offset_, ad.velocity_, ad.integral_)
    with pytest.raises(ValueError, match="e_force"):
        ad.step(1.0, [math.nan, 0.0, 0.0], [0.0, 0.0, 0.0], q)
    for b, a in zip(before, (ad.offset_, ad.velocity_, ad.integral_), strict=True):
        np.testing.assert_array_equal(a, b)  # a rejected step changes nothing


def test_scalar_profile_equals_the_matrix_path():
    rng = np.random.default_rng(3)
    c = np.exp(-math.log(100.0) * np.linspace(0.0, 1.0, 25))
    h = np.full(25, 200.0)
    p = rbf_profile(rng.normal(size=(25, 6)), c, h, math.log(100.0))
    s = np.linspace(0.0, 1.0, 11)
    batch = p(s)  # matrix products, no kernel
    for i, si in enumerate(s.tolist()):
        np.testing.assert_allclose(p(si), batch[i], rtol=1e-12, atol=1e-12)


def test_dmp_step_reaches_the_goal_and_equals_its_rollout():
    d = _demo_dmp()
    grid = np.arange(1, 3001) * 2e-3  # 3 tau: at rest at the goal
    Y = d.rollout(grid)
    d.reset()
    steps = np.array([d.step(2e-3)[0] for _ in grid])
    np.testing.assert_allclose(steps, Y, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(Y[-1, :3], d.goal_[:3], atol=1e-5)
    assert abs(float(Y[-1, 3:] @ d.goal_[3:])) == pytest.approx(1.0, abs=1e-9)


# ----------------------------------------------------------------- ASM_NO_NUMBA path

_SCENARIO = textwrap.dedent(
    """
    import sys, numpy as np
    sys.path.insert(0, {here!r})
    from test_control_kernels import _joint_scenario, _scenario
    from asm import _control_kernels as ck
    np.save(sys.argv[1], _scenario())
    np.save(sys.argv[2], _joint_scenario())
    print(ck.AVAILABLE, type(ck.dmp_step).__name__, type(ck.joint_step).__name__)
    """
)


# ----------------------------------------------------------------- DMPs without forcing term


def _unforced(dmp):
    """The fitted DMP with every forcing weight 0 (public parameter vector, eq. 16 alone)."""
    v = dmp.to_vector()
    v[: dmp.weights_.size] = 0.0
    return dmp.from_vector(v)


def _critically_damped(t, y0, goal, tau, alpha_z):
    """``y(t)``, ``yd(t)`` of ``tau^2 ydd = az bz (g - y) - az tau yd`` with ``bz = az / 4``
    from rest at ``y0``: a double pole at ``-w``, ``w = az / (2 tau)``."""
    w = alpha_z / (2.0 * tau)
    e = np.exp(-w * t)[:, None]
    y = goal + (y0 - goal) * (1.0 + w * t)[:, None] * e
    yd = -(y0 - goal) * (w * w * t)[:, None] * e
    return y, yd


@pytest.mark.parametrize("dt", [1e-3, 2.3e-2])  # one sub-step, and several per interval
@pytest.mark.parametrize("slowdown", [1.0, 2.0])
def test_the_joint_dmp_without_forcing_is_the_closed_form(dt, slowdown):
    """Also with a constant coupling ``zeta``: the goal moves to ``g + zeta / (az bz)``; a
    slow-down ``k`` (phase_stopping="time") is the same system with ``tau`` times ``k``."""
    d = _unforced(_joint_dmp())
    az, bz = d.gains_
    assert bz == az / 4.0
    zeta = np.linspace(-2.0, 3.0, d.n_dims_)
    d.reset()
    n = 120
    out = np.array(
        [np.concatenate(d.step(dt, coupling=zeta, slowdown=slowdown)[:2]) for _ in range(n)]
    )
    t = dt * np.arange(1, n + 1)
    tau = d.tau_ * slowdown
    y, yd = _critically_damped(t, d.start_, d.goal_ + zeta / (az * bz), tau, az)
    np.testing.assert_allclose(out[:, : d.n_dims_], y, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(out[:, d.n_dims_ :], yd, rtol=1e-9, atol=1e-10)
    # the phase decays exactly: x(t) = exp(-alpha_x t / tau)
    assert d.phase == pytest.approx(math.exp(-d.alpha_x * t[-1] / tau), rel=1e-12)
    assert d.time == pytest.approx(t[-1], rel=1e-12)


def test_the_cartesian_dmp_without_forcing_turns_along_the_closed_form():
    """Position and orientation: the goal error ``2 log(g conj(q))`` decays as the same
    critically damped system, along a fixed axis (Ude et al. 2014)."""
    d = _unforced(_demo_dmp())
    az, _ = d.gains_
    start = np.concatenate([[0.1, -0.2, 0.3], qexp(np.array([0.0, 0.0, 0.0]))])
    goal = np.concatenate([[0.0, 0.0, 0.2], qexp(np.array([0.2, -0.1, 0.3]))])
    d.reset(start=start, goal=goal)
    dt, n = 2e-3, 800
    poses = np.array([d.step(dt)[0] for _ in range(n)])
    t = dt * np.arange(1, n + 1)
    p, _ = _critically_damped(t, start[:3], goal[:3], d.tau_, az)
    np.testing.assert_allclose(poses[:, :3], p, rtol=1e-10, atol=1e-12)
    r0 = rotation_error(goal[3:], start[3:])
    r_want, _ = _critically_damped(t, r0, np.zeros(3), d.tau_, az)
    np.testing.assert_allclose(rotation_error(goal[3:], poses[:, 3:]), r_want, atol=1e-10)
    np.testing.assert_allclose(np.linalg.norm(poses[:, 3:], axis=1), 1.0, atol=1e-12)


def _scenario() -> np.ndarray:
    """DMP steps (coupling, phase error, slow-down, offsets), admittance, offsets, profile, and
    the fused control period."""
    rng = np.random.default_rng(0)
    d = _demo_dmp(alpha_s=1.0)
    d.reset()
    rows = []
    for i in range(300):
        kw = {"coupling": rng.normal(size=6)} if i % 5 == 0 else {}
        if i % 7 == 0:
            kw["phase_error"] = rng.normal(size=2)
        if i == 150:
            d.set_offset(np.array([0.01, 0.0, 0.02, 0.1, 0.0, 0.05]), np.full(6, 0.1))
        dt = [1e-3, 2e-3, 1.3e-3][i % 3]
        y, yd, ydd = d.step(dt, slowdown=1.7 if i % 11 == 0 else 1.0, **kw)
        rows.append(np.concatenate([y, yd, ydd]))
    ad = AdmittanceAdapter(mass=[0.5, 0.0, 0.0], integral_gain=0.01, max_offset=0.005)
    for i in range(200):
        R = qmul(qexp(rng.normal(size=3) * 0.3), [1.0, 0.0, 0.0, 0.0]) if i % 2 else None
        dp, dr = ad.step(1e-3, rng.normal(size=3) * 30.0, rng.normal(size=3), R)
        off = apply_offsets(rows[i][:7], dp, dr)
        rows.append(np.concatenate([dp, dr, off, ad.velocity_[:5], [ad.n_saturated_]]))
    c = np.exp(-math.log(100.0) * np.linspace(0.0, 1.0, 25))
    p = rbf_profile(rng.normal(size=(25, 6)), c, np.full(25, 200.0), math.log(100.0))
    rows += [np.concatenate([p(s), np.zeros(13)]) for s in np.linspace(0.0, 1.0, 50).tolist()]
    # the fused control period (asm.control), closing the loop on its own command
    d = _demo_dmp()
    d.reset()
    ad = AdmittanceAdapter(mass=[0.5, 0.0, 0.0], integral_gain=0.01, max_offset=0.002)
    loop = AdmittanceLoop(ad, d, 1e-3)
    tcp = rows[0][:7].copy()
    for i in range(150):
        tcp, _, off, ad_off = loop.step(tcp, rng.normal(size=6) * 20.0, 1e-3 / (1 + i % 3))
        rows.append(np.concatenate([tcp, off, ad_off]))
    return np.array(rows)


def test_python_path_equals_the_compiled_path(tmp_path):
    out, joint = tmp_path / "scenario.npy", tmp_path / "joint.npy"
    env = {**os.environ, "ASM_NO_NUMBA": "1"}
    code = _SCENARIO.format(here=os.path.dirname(__file__))
    res = subprocess.run(
        [sys.executable, "-c", code, str(out), str(joint)], env=env, capture_output=True, text=True
    )
    assert res.returncode == 0, res.stderr
    assert res.stdout.split() == ["False", "function", "function"]  # the Python sources ran
    np.testing.assert_allclose(np.load(out), _scenario(), rtol=1e-12, atol=1e-14)
    # the same products, up to the ulps of exp that differ by CPU (see ACROSS_CPUS)
    np.testing.assert_allclose(np.load(joint), _joint_scenario(), **ACROSS_CPUS)


def _joint_scenario() -> np.ndarray:
    """Joint-space DMP steps (coupling, phase-stopping intervals, slow-downs, offsets, dt)."""
    rng = np.random.default_rng(7)
    rows = []
    for mode in ("time", "phase"):
        d = _joint_dmp(alpha_s=3.0, phase_stopping=mode)
        d.reset()
        for i in range(400):
            kw = {}
            if i % 3:
                kw["coupling"] = rng.normal(size=7) * 2.0
            if 100 <= i < 160 or i % 17 == 0:  # a phase-stopping interval, and single steps
                kw["phase_error"] = rng.normal(size=2) * 0.5
            if i % 23 == 0:
                kw["slowdown"] = 1.0 + 3.0 * rng.random()
            if i == 250:
                d.set_offset(rng.normal(size=7) * 0.01, rng.normal(size=7) * 0.1)
            dt = [1e-3, 2.5e-3, 7e-3][i % 3]
            out = d.step(dt, **kw)
            rows.append(np.concatenate([*out, [d.phase, d.time]]))
    return np.array(rows)


def test_a_refused_coupling_with_a_new_dt_changes_nothing():
    """A step refused after its new interval was loaded leaves the DMP as it was."""
    d = _joint_dmp()
    d.reset()
    d.step(2e-3, coupling=np.full(7, 0.1))
    twin = copy.deepcopy(d)
    with pytest.raises(ValueError, match=r"coupling: expected finite values \(found NaN or inf"):
        d.step(7e-3, coupling=np.full(7, math.nan))  # a new dt, then refused
    assert (d.phase, d.time) == (twin.phase, twin.time)
    for g, w in zip(d.step(2e-3), twin.step(2e-3), strict=True):
        np.testing.assert_array_equal(g, w)
    with pytest.raises(ValueError, match="coupling: expected shape"):
        d.step(2e-3, coupling=np.zeros(6))
    zeta = np.full(7, 0.1, dtype=np.float32)  # another dtype: converted, as np.add did
    want = twin.step(2e-3, coupling=zeta.astype(np.float64))
    for g, w in zip(d.step(2e-3, coupling=zeta), want, strict=True):
        np.testing.assert_array_equal(g, w)


def test_a_changed_quaternion_helper_drops_the_stale_kernel_cache(tmp_path):
    # numba keys the cache on the kernel's own file; the stamp covers the helpers' file
    src = tmp_path / "quaternion.py"
    src.write_text("a = 1\n")
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    stale = [cache / "_control_kernels._dmp_step-70.py311.nbi", cache / "_control_kernels.x.1.nbc"]
    other = cache / "quaternion._qmul4-10.py311.nbi"
    for f in (*stale, other):
        f.write_bytes(b"x")
    ck._drop_stale_cache(cache, src)  # no stamp yet: built by an unknown source
    assert not any(f.exists() for f in stale) and other.exists()
    for f in stale:
        f.write_bytes(b"x")
    ck._drop_stale_cache(cache, src)  # same source: the cache is kept
    assert all(f.exists() for f in stale)
    src.write_text("a = 2\n")
    ck._drop_stale_cache(cache, src)  # the helper changed: dropped
    assert not any(f.exists() for f in stale) and other.exists()
