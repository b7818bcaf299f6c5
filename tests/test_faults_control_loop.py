"""Bad input to the control loop: rejected with a ValueError naming the argument, state unchanged.

Covers the DMP step (Kramberger et al. 2016, Appendix, eqs. 16-18; Girgin and Ugur, §II-B,
eq. 6), the hyper-parameter ranges of DMP, CartesianDMP and CanonicalSystem, the coupling term
(Girgin and Ugur, eq. 5), the admittance law (Kramberger et al. 2016, §III-C) and the
iterative offset learner. Known answer for "unchanged": after a rejected call the object's
state arrays equal those saved before it, and the next valid call returns exactly what an
untouched copy returns.
"""

from __future__ import annotations

import copy
import importlib.util
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from asm.admittance import AdmittanceAdapter
from asm.coupling import ForceCoupling
from asm.dmp import DMP, CartesianDMP
from asm.ilc import IterativeOffsetLearner
from asm.phase import CanonicalSystem
from asm.quaternion import qexp, qmul

BAD_FLOATS = [math.nan, math.inf, -math.inf]
NON_FINITE = st.sampled_from(BAD_FLOATS)


def _joint_dmp(**kw) -> DMP:
    t = np.linspace(0.0, 1.0, 101)
    s = t
    mj = 10 * s**3 - 15 * s**4 + 6 * s**5
    y = np.column_stack((0.5 * mj, -0.3 * mj + 0.1 * np.sin(np.pi * s), mj**2))
    return DMP(n_basis=15, **kw).fit(t, y)


def _cartesian_dmp(**kw) -> CartesianDMP:
    t = np.linspace(0.0, 1.0, 101)
    mj = 10 * t**3 - 15 * t**4 + 6 * t**5
    axis = np.array([0.2, 0.3, 0.9]) / np.linalg.norm([0.2, 0.3, 0.9])
    q = qmul(qexp(0.5 * 1.0 * mj[:, None] * axis), np.array([0.0, 1.0, 0.0, 0.0]))
    p = np.column_stack((0.5 + 0.1 * mj, 0.2 * np.sin(np.pi * t), 0.4 - 0.3 * mj))
    return CartesianDMP(n_basis=15, **kw).fit(t, np.hstack((p, q)))


JOINT = _joint_dmp(alpha_s=1.0)
CART = _cartesian_dmp(alpha_s=1.0)


def _running(template):
    """A copy of ``template`` stepped a little (with coupling and an offset)."""
    d = copy.deepcopy(template)
    d.reset()
    n = d.n_dims_
    for _ in range(5):
        d.step(0.002, coupling=np.full(n, 0.05), phase_error=np.array([0.1, 0.2]))
    d.set_offset(np.full(n, 0.01), np.full(n, 0.02))
    return d


def _snapshot(d):
    r = d._run
    return {
        "W": r.W.copy(),
        "x": r.x,
        "t": r.t,
        "dt": r.dt,
        "coupled": r.coupled,
        "q": r.q,
        "e": getattr(r, "e", None),
        "dy": copy.deepcopy(r.dy),
        "dyd": None if r.dyd is None else r.dyd.copy(),
        "P": r.P.copy(),
        "k": r.k,
    }


def _assert_same(a, b):
    assert a.keys() == b.keys()
    for key in a:
        va, vb = a[key], b[key]
        if isinstance(va, np.ndarray):
            assert np.array_equal(va, vb), key
        elif isinstance(va, tuple) and va and isinstance(va[0], np.ndarray | tuple):
            assert repr(va) == repr(vb), key
        else:
            assert va == vb, key


def _assert_rejected_and_unchanged(d, call, name):
    twin = copy.deepcopy(d)
    before = _snapshot(d)
    with pytest.raises(ValueError, match=name):
        call(d)
    _assert_same(before, _snapshot(d))
    # the next valid step is exactly the untouched copy's
    n = d.n_dims_
    got = d.step(0.002, coupling=np.full(n, 0.03))
    want = twin.step(0.002, coupling=np.full(n, 0.03))
    for g, w in zip(got, want, strict=True):
        assert np.array_equal(g, w)


# --------------------------------------------------------------------------- DMP.step


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
@settings(max_examples=25, deadline=None)
@given(data=st.data())
def test_non_finite_coupling_is_rejected_and_leaves_the_state(template, data):
    d = _running(template)
    n = d.n_dims_
    zeta = np.full(n, 0.1)
    idx = data.draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=n, unique=True))
    zeta[idx] = data.draw(NON_FINITE)
    as_list = data.draw(st.booleans())
    arg = zeta.tolist() if as_list else zeta
    _assert_rejected_and_unchanged(d, lambda dm: dm.step(0.002, coupling=arg), "coupling")


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
@pytest.mark.parametrize("shape", [(2,), (7,), (3, 2), ()])
def test_coupling_of_the_wrong_shape_is_rejected(template, shape):
    d = _running(template)
    if shape == (d.n_dims_,):
        shape = (d.n_dims_ + 1,)
    _assert_rejected_and_unchanged(
        d, lambda dm: dm.step(0.002, coupling=np.zeros(shape)), "coupling: expected shape"
    )


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
@pytest.mark.parametrize("dt", [math.nan, math.inf, -math.inf, 0.0, -0.001, "0.001", None])
def test_bad_dt_is_rejected(template, dt):
    d = _running(template)
    _assert_rejected_and_unchanged(d, lambda dm: dm.step(dt), "dt")


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
def test_a_dt_needing_too_many_substeps_is_rejected(template):
    d = _running(template)
    _assert_rejected_and_unchanged(d, lambda dm: dm.step(1e4), "dt: expected at most")


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
@pytest.mark.parametrize("slowdown", [math.nan, math.inf, 0.0, -2.0])
def test_bad_slowdown_is_rejected(template, slowdown):
    d = _running(template)
    _assert_rejected_and_unchanged(
        d, lambda dm: dm.step(0.002, coupling=np.ones(dm.n_dims_), slowdown=slowdown), "slowdown"
    )


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
@settings(max_examples=20, deadline=None)
@given(
    bad=NON_FINITE,
    size=st.integers(1, 6),
    where=st.integers(0, 5),
    with_coupling=st.booleans(),
)
def test_non_finite_phase_error_is_rejected(template, bad, size, where, with_coupling):
    d = _running(template)
    e = np.full(size, 0.3)
    e[where % size] = bad
    zeta = np.ones(d.n_dims_) if with_coupling else None
    _assert_rejected_and_unchanged(
        d, lambda dm: dm.step(0.002, coupling=zeta, phase_error=e), "phase_error"
    )


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
def test_phase_error_that_is_not_a_vector_is_rejected(template):
    d = _running(template)
    _assert_rejected_and_unchanged(
        d, lambda dm: dm.step(0.002, phase_error=np.ones((2, 2))), "phase_error"
    )


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
def test_overflowing_phase_error_is_rejected(template):
    d = _running(template)
    with np.errstate(over="ignore"):  # ||e||^2 overflows to inf: rejected, not integrated
        _assert_rejected_and_unchanged(
            d, lambda dm: dm.step(0.002, phase_error=np.array([1e200])), "phase_error"
        )


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
def test_one_nan_does_not_poison_the_following_steps(template):
    """The issue: a NaN coupling used to make every later step NaN until reset()."""
    d = _running(template)
    n = d.n_dims_
    with pytest.raises(ValueError, match="coupling"):
        d.step(0.002, coupling=np.full(n, np.nan))
    for _ in range(50):
        out = d.step(0.002, coupling=np.full(n, 0.05))
    assert all(np.all(np.isfinite(a)) for a in out)


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
def test_set_offset_rejects_bad_input_without_changing_the_offsets(template):
    d = _running(template)
    before = _snapshot(d)
    n = d.n_dims_
    with pytest.raises(ValueError, match="dyd"):
        d.set_offset(np.zeros(n), np.full(n, np.nan))  # dy valid, dyd not: neither is set
    with pytest.raises(ValueError, match="dy"):
        d.set_offset(np.zeros(n + 1))
    _assert_same(before, _snapshot(d))


# --------------------------------------------------------------------------- hyper-parameters

DMP_BAD_PARAMS = [
    ("alpha_z", 1e300),
    ("alpha_z", math.nan),
    ("alpha_z", 0.0),
    ("alpha_z", -25.0),
    ("alpha_z", math.inf),
    ("alpha_z", "25"),
    ("beta_z", 1e300),
    ("beta_z", -1.0),
    ("alpha_x", 1e300),
    ("alpha_x", 0.0),
    ("alpha_x", math.nan),
    ("alpha_s", -1.0),
    ("alpha_s", 1e300),
    ("alpha_s", math.nan),
    ("overlap", 1.0),
    ("overlap", 0.0),
    ("overlap", math.nan),
    ("rest_pad", 1e300),
    ("rest_pad", -0.1),
    ("n_basis", 0),
    ("n_basis", 10.5),
    ("n_basis", True),
    ("n_basis", 10**9),
    ("phase_stopping", "both"),
]


@pytest.mark.parametrize("cls", [DMP, CartesianDMP])
@pytest.mark.parametrize(("name", "value"), DMP_BAD_PARAMS)
def test_bad_hyper_parameters_are_rejected_by_fit_and_leave_the_fit(cls, name, value):
    good = JOINT if cls is DMP else CART
    d = copy.deepcopy(good)
    t = good.times_
    y = good.rollout()
    weights = d.weights_.copy()
    d.set_params(**{name: value})  # __init__/set_params only store (scikit-learn rules)
    with pytest.raises(ValueError, match=name):
        d.fit(t, y)
    assert np.array_equal(d.weights_, weights)
    assert d.gains_ == good.gains_ and np.array_equal(d.centers_, good.centers_)


def test_validation_does_not_override_sklearns_validate_params():
    from sklearn.base import BaseEstimator

    for cls in (DMP, CartesianDMP):
        assert cls._validate_params is BaseEstimator._validate_params


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
@pytest.mark.parametrize("tau", [1e300, 0.0, -1.0, math.nan, math.inf, 1e-9])
def test_bad_tau_is_rejected_by_reset_and_rollout(template, tau):
    d = _running(template)
    before = _snapshot(d)
    with pytest.raises(ValueError, match="tau"):
        d.reset(tau=tau)
    with pytest.raises(ValueError, match="tau"):
        d.rollout(tau=tau)
    _assert_same(before, _snapshot(d))


def test_the_documented_extremes_still_integrate_finitely():
    """The upper bounds are usable: fit and rollout stay finite at alpha_z = beta_z = 1e4."""
    d = DMP(n_basis=15, alpha_z=1e4, beta_z=1e4, alpha_x=100.0, rest_pad=10.0)
    t = np.linspace(0.0, 1.0, 101)
    d.fit(t, np.sin(t)[:, None])
    assert np.all(np.isfinite(d.rollout()))
    d.reset(tau=1e6)
    assert np.all(np.isfinite(d.step(0.001)[0]))


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"alpha_x": 1e300}, "alpha_x"),
        ({"alpha_x": 0.0}, "alpha_x"),
        ({"alpha_x": math.nan}, "alpha_x"),
        ({"alpha_s": -1.0}, "alpha_s"),
        ({"alpha_s": 1e300}, "alpha_s"),
        ({"alpha_s": "x"}, "alpha_s"),
    ],
)
def test_canonical_system_rejects_bad_parameters(kw, name):
    with pytest.raises(ValueError, match=name):
        CanonicalSystem(**kw)


@settings(max_examples=20, deadline=None)
@given(
    arg=st.sampled_from(["dt", "tau", "slowdown"]),
    bad=st.sampled_from([math.nan, math.inf, 0.0, -1.0, 1e300]),
)
def test_canonical_system_step_rejects_bad_arguments(arg, bad):
    cs = CanonicalSystem(alpha_s=1.0)
    kw = {"x": 0.5, "dt": 0.01, "tau": 1.0, "slowdown": 1.0}
    if arg == "dt" and bad == 1e300:
        bad = math.nan  # any positive finite dt is allowed
    if arg == "slowdown" and bad == 1e300:
        bad = math.inf
    kw[arg] = bad
    with pytest.raises(ValueError, match=arg):
        cs.step(**kw)


# --------------------------------------------------------------------------- ForceCoupling

J6 = np.arange(42, dtype=float).reshape(6, 7) / 10.0


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"K1": 1e300}, "K1"),
        ({"K1": math.nan}, "K1"),
        ({"K1": -1.0}, "K1"),
        ({"K1": "ten"}, "K1"),
        ({"K1": [[1.0, 2.0], [2.0, 1.0]]}, "K1"),  # indefinite
        ({"K2": 1e300}, "K2"),
        ({"K2": [1.0, math.inf, 1.0]}, "K2"),
        ({"K2": [1.0, 1.0], "channels": (0, 1, 5)}, "K2"),
        ({"channels": (0, 1, 1)}, "channels"),
        ({"channels": (-1, 2)}, "channels"),
        ({"channels": (0.5, 2)}, "channels"),
        ({"channels": ()}, "channels"),
        ({"channels": [[0, 1]]}, "channels"),
        ({"channels": (True, False)}, "channels"),
        ({"damping": 0.0}, "damping"),
        ({"damping": math.nan}, "damping"),
        ({"damping": 1e300}, "damping"),
        ({"mapping": "pinv"}, "mapping"),
    ],
)
def test_force_coupling_rejects_bad_construction(kw, name):
    with pytest.raises(ValueError, match=name):
        ForceCoupling(**kw)


@pytest.mark.parametrize("mapping", ["transpose", "damped_pinv"])
def test_an_out_of_range_channel_is_a_value_error_naming_channels(mapping):
    c = ForceCoupling(K1=1.0, K2=1.0, channels=(0, 1, 6), mapping=mapping)
    with pytest.raises(ValueError, match="channels: index 6 is out of range"):
        c(J6, np.ones(6), np.zeros(6))
    with pytest.raises(ValueError, match="channels"):
        c.error(np.ones(6), np.zeros(6), 6)


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
@pytest.mark.parametrize("mapping", ["transpose", "damped_pinv"])
@pytest.mark.parametrize("gains", [(10.0, 1.0), (np.full(7, 2.0), np.ones(3))])
@settings(max_examples=15, deadline=None)
@given(arg=st.sampled_from(["J", "F", "F_des"]), bad=NON_FINITE, where=st.integers(0, 41))
def test_force_coupling_rejects_non_finite_inputs(mapping, gains, arg, bad, where):
    K1, K2 = gains
    ch = None if np.ndim(K2) == 0 else (0, 1, 5)
    c = ForceCoupling(K1=K1, K2=K2, channels=ch, mapping=mapping)
    args = {"J": J6.copy(), "F": np.ones(6), "F_des": np.full(6, 0.5)}
    a = args[arg]
    if ch is not None and arg != "J":
        where = ch[where % 3]  # a used channel (a dropped one does not enter zeta)
    elif ch is not None:
        where = ch[where % 3] * 7 + where % 7
    a.flat[where % a.size] = bad
    with pytest.raises(ValueError, match=arg):
        c(**args)


def test_force_coupling_known_answer_is_unchanged_by_the_checks():
    c = ForceCoupling(K1=10.0, K2=1.0, channels=(0, 1, 5))
    F = np.array([1.0, -2.0, 100.0, 100.0, 100.0, 0.5])
    want = 10.0 * J6[[0, 1, 5]].T @ (F[[0, 1, 5]] - 0.0)
    assert np.array_equal(c(J6, F, np.zeros(6)), want)


def test_force_coupling_names_a_k1_that_does_not_fit_j():
    c = ForceCoupling(K1=np.ones(3), K2=1.0)
    with pytest.raises(ValueError, match="K1: expected size 7"):
        c(J6, np.ones(6), np.zeros(6))


# --------------------------------------------------------------------------- AdmittanceAdapter


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"stiffness": 1e300}, "stiffness"),
        ({"stiffness": math.nan}, "stiffness"),
        ({"stiffness": -1.0}, "stiffness"),
        ({"damping": [1.0, 2.0]}, "damping"),
        ({"damping": 1e300}, "damping"),
        ({"mass": 1e300}, "mass"),
        ({"rot_stiffness": math.inf}, "rot_stiffness"),
        ({"rot_damping": "x"}, "rot_damping"),
        ({"rot_mass": -0.1}, "rot_mass"),
        ({"integral_gain": 1e300}, "integral_gain"),
        ({"rot_integral_gain": math.nan}, "rot_integral_gain"),
        ({"max_offset": 0.0}, "max_offset"),
        ({"max_offset": 1e300}, "max_offset"),
        ({"max_offset": math.nan}, "max_offset"),
        ({"wrench_on": "robot"}, "wrench_on"),
        ({"mass": 0.0, "damping": 0.0}, "damping"),
    ],
)
def test_admittance_rejects_bad_parameters(kw, name):
    with pytest.raises(ValueError, match=name):
        AdmittanceAdapter(**kw)


def _adapter_state(a):
    # the whole state: the spring-damper part is offset_ - integral_
    return (list(a.offset_), list(a.velocity_), list(a.integral_), a.n_saturated_)


def _stepped_adapter(**kw):
    a = AdmittanceAdapter(mass=0.5, integral_gain=0.01, **kw)
    for _ in range(10):
        a.step(1e-3, np.array([3.0, -1.0, 2.0]), np.array([0.1, 0.0, -0.2]), np.eye(3))
    return a


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
@settings(max_examples=25, deadline=None)
@given(
    arg=st.sampled_from(["dt", "e_force", "e_torque", "R"]),
    bad=NON_FINITE,
    where=st.integers(0, 8),
)
def test_admittance_step_rejects_bad_input_and_keeps_its_state(arg, bad, where):
    a = _stepped_adapter()
    twin = copy.deepcopy(a)
    args = {"dt": 1e-3, "e_force": np.ones(3), "e_torque": np.ones(3), "R": np.eye(3)}
    if arg == "dt":
        args["dt"] = bad
    else:
        args[arg] = args[arg].copy()
        args[arg].flat[where % args[arg].size] = bad
    before = _adapter_state(a)
    with pytest.raises(ValueError, match=arg):
        a.step(**args)
    assert _adapter_state(a) == before
    ok = (1e-3, np.ones(3), np.ones(3), np.eye(3))
    for g, w in zip(a.step(*ok), twin.step(*ok), strict=True):
        assert np.array_equal(g, w)


@pytest.mark.parametrize("dt", [0.0, -1e-3, 11.0, "0.001", None])
def test_admittance_step_rejects_a_bad_period(dt):
    a = _stepped_adapter()
    before = _adapter_state(a)
    with pytest.raises(ValueError, match="dt"):
        a.step(dt, np.ones(3), np.ones(3))
    assert _adapter_state(a) == before


# --------------------------------------------------------------------------- IterativeOffsetLearner


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"n_basis": 1}, "n_basis"),
        ({"n_basis": 1e300}, "n_basis"),
        ({"n_basis": 2.5}, "n_basis"),
        ({"n_basis": math.nan}, "n_basis"),
        ({"gain": 2.0}, "gain"),
        ({"gain": 2.5}, "gain"),
        ({"gain": 1e300}, "gain"),
        ({"gain": math.nan}, "gain"),
        ({"forgetting": 1.0}, "forgetting"),
        ({"forgetting": -0.1}, "forgetting"),
        ({"n_dims": 0}, "n_dims"),
        ({"n_dims": 10**9}, "n_dims"),
        ({"width": 1e300}, "width"),
        ({"width": 0.0}, "width"),
        ({"ridge": 1e300}, "ridge"),
        ({"ridge": -1.0}, "ridge"),
    ],
)
def test_learner_rejects_bad_parameters(kw, name):
    with pytest.raises(ValueError, match=name):
        IterativeOffsetLearner(**kw)


@settings(max_examples=15, deadline=None)
@given(arg=st.sampled_from(["s", "offsets"]), bad=NON_FINITE, where=st.integers(0, 59))
def test_learner_update_rejects_non_finite_samples_and_keeps_its_weights(arg, bad, where):
    il = IterativeOffsetLearner(n_basis=8, n_dims=3)
    s = np.linspace(0.0, 1.0, 20)
    il.update(s, np.column_stack((s, s**2, np.ones_like(s))))
    w = il.weights_.copy()
    args = {"s": s.copy(), "offsets": np.ones((20, 3))}
    args[arg].flat[where % args[arg].size] = bad
    with pytest.raises(ValueError, match=arg):
        il.update(**args)
    assert np.array_equal(il.weights_, w) and il.n_updates_ == 1


@pytest.mark.parametrize("s", [math.nan, math.inf, np.array([0.2, math.nan])])
def test_learner_call_rejects_a_non_finite_progress(s):
    il = IterativeOffsetLearner(n_basis=8, n_dims=3)
    with pytest.raises(ValueError, match=r"s: expected (a )?finite"):
        il(s)


def test_canonical_system_rejects_an_overflowing_slowdown():
    cs = CanonicalSystem(alpha_s=1e12)
    with pytest.raises(ValueError, match="error: the slow-down"):
        cs.step(0.5, 0.01, 1.0, error=np.array([1e200]), slowdown=2.0)
    with pytest.raises(ValueError, match="error: expected a finite"):
        cs.rate_factor(np.array([np.nan]))


# --------------------------------------------------------------------------- issue 18: bounds


def _unit_and_finite(out):
    pose = out[0]
    assert all(np.all(np.isfinite(a)) for a in out)
    assert abs(float(np.linalg.norm(pose[3:])) - 1.0) < 1e-12


@settings(max_examples=40, deadline=None)
@given(
    log_mag=st.floats(-3.0, 17.0),
    direction=st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6),
    steps=st.integers(1, 20),
    dt=st.sampled_from([1e-3, 0.02, 0.3]),
)
def test_cartesian_step_gives_a_unit_quaternion_for_every_accepted_coupling(
    log_mag, direction, steps, dt
):
    """Issue 18: a rotational coupling of 1e200 gave a NaN quaternion. Every coupling the
    step accepts (summed magnitude up to COUPLING_MAX) gives finite outputs and |q| = 1."""
    from asm.dmp import COUPLING_MAX

    d = copy.deepcopy(CART)
    d.reset()
    v = np.array(direction)
    if not np.abs(v).sum() > 1e-3:
        v = np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0])
    zeta = v / np.abs(v).sum() * min(10.0**log_mag, COUPLING_MAX)
    for _ in range(steps):
        out = d.step(dt, coupling=zeta)
        _unit_and_finite(out)


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
@pytest.mark.parametrize("value", [1e200, -1e200, 1.01e17, 1e308])
def test_a_coupling_beyond_its_bound_is_refused_and_leaves_the_state(template, value):
    from asm.dmp import COUPLING_MAX

    d = _running(template)
    zeta = np.zeros(d.n_dims_)
    zeta[-1] = value  # the rotational z axis for the CartesianDMP (the case)
    assert abs(value) > COUPLING_MAX
    _assert_rejected_and_unchanged(
        d, lambda dm: dm.step(0.002, coupling=zeta), "coupling: expected finite values"
    )


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
def test_couplings_at_the_bound_still_integrate_finitely(template):
    from asm.dmp import COUPLING_MAX

    d = _running(template)
    n = d.n_dims_
    for sign in (1.0, -1.0):
        for _ in range(200):
            out = d.step(0.01, coupling=np.full(n, sign * COUPLING_MAX / n))
            assert all(np.all(np.isfinite(a)) for a in out)
    if n == 6:
        _unit_and_finite(out)


@settings(max_examples=40, deadline=None)
@given(
    log_mag=st.floats(-6.0, 9.0),
    axis=st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3),
)
def test_cartesian_rotation_offsets_up_to_the_bound_give_a_unit_quaternion(log_mag, axis):
    """Issue 18: set_offset with a 1e300 rotation gave a NaN quaternion."""
    from asm.dmp import VALUE_MAX

    d = copy.deepcopy(CART)
    d.reset()
    a = np.array(axis)
    if not np.linalg.norm(a) > 1e-3:
        a = np.array([1.0, 0.0, 0.0])
    r = a / np.linalg.norm(a) * min(10.0**log_mag, VALUE_MAX)
    d.set_offset(np.concatenate(([0.0, 0.0, 0.0], r)))
    _unit_and_finite(d.step(0.002))


def test_a_rotation_offset_is_the_rotation_of_its_angle_modulo_two_pi():
    """The exponential is periodic: 2 pi k added to the angle gives the same orientation."""
    a = copy.deepcopy(CART)
    b = copy.deepcopy(CART)
    a.reset()
    b.reset()
    u = np.array([0.0, 0.6, 0.8])
    a.set_offset(np.concatenate((np.zeros(3), 0.3 * u)))
    b.set_offset(np.concatenate((np.zeros(3), (0.3 + 2 * np.pi * 1000) * u)))
    qa, qb = a.step(0.002)[0][3:], b.step(0.002)[0][3:]
    # q and -q are the same orientation; the angle's float spacing at 6283 rad is 1e-12
    assert min(np.abs(qa - qb).max(), np.abs(qa + qb).max()) < 1e-9


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
@pytest.mark.parametrize(
    ("dy", "dyd", "name"),
    [
        (1e300, None, "dy"),  # the rotation offset (last entry)
        (1.01e9, None, "dy"),
        (None, 1e300, "dyd"),
        ("x", None, "dy"),
        (1j, None, "dy"),
        (None, 10**400, "dyd"),
    ],
)
def test_set_offset_refuses_values_beyond_the_bound_and_keeps_the_offsets(template, dy, dyd, name):
    d = _running(template)
    before = _snapshot(d)
    n = d.n_dims_

    def vec(v):
        if v is None:
            return None
        a = np.zeros(n, dtype=object)
        a[:] = 0.0
        a[-1] = v
        return a.tolist()

    with pytest.raises(ValueError, match=rf"^{name}: expected"):
        d.set_offset(vec(dy) if dy is not None else np.zeros(n), vec(dyd))
    _assert_same(before, _snapshot(d))


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
@pytest.mark.parametrize("arg", ["start", "goal"])
@pytest.mark.parametrize("value", [1e307, -2e9, "x", 10**400])
def test_reset_refuses_a_start_or_goal_beyond_the_bound(template, arg, value):
    """Issue 18: a goal of 1e307 was accepted, then the step went to NaN."""
    d = _running(template)
    before = _snapshot(d)
    p = template.goal_.astype(object)
    p[0] = value
    with pytest.raises(ValueError, match=rf"^{arg}: expected"):
        d.reset(**{arg: p.tolist()})
    with pytest.raises(ValueError, match=rf"^{arg}: expected"):
        d.rollout(**{arg: p.tolist()})
    _assert_same(before, _snapshot(d))


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
def test_starts_and_goals_at_the_bound_step_finitely(template):
    from asm.dmp import VALUE_MAX

    d = copy.deepcopy(template)
    g = template.goal_.copy()
    s = template.start_.copy()
    g[:3], s[:3] = VALUE_MAX, -VALUE_MAX
    d.reset(start=s, goal=g)
    for _ in range(300):
        out = d.step(0.01, coupling=np.full(d.n_dims_, 1e3))
        assert all(np.all(np.isfinite(a)) for a in out)
    assert np.allclose(out[0][:3], VALUE_MAX, rtol=1e-3)  # it reaches the far goal


@pytest.mark.parametrize("cls", [DMP, CartesianDMP])
def test_fit_refuses_positions_beyond_the_bound_and_durations_out_of_range(cls):
    good = JOINT if cls is DMP else CART
    t, y = good.times_, good.rollout()
    d = cls(n_basis=15)
    big = y.copy()
    big[10, 0] = 1e300
    with pytest.raises(ValueError, match=r"^y: expected values of magnitude <= 1e\+09"):
        d.fit(t, big)
    with pytest.raises(ValueError, match=r"^t: expected a duration"):
        d.fit(t * 1e7, y)  # 1e7 s, beyond TAU_MAX = 1e6 s
    with pytest.raises(ValueError, match=r"^yd: expected values of magnitude"):
        d.fit(t, y, yd=np.full((t.size, good.weights_.shape[1]), 1e300))
    with pytest.raises(ValueError, match=r"^t: expected an array of time stamps"):
        d.fit([0.0, 10**400], y[:2])
    assert not hasattr(d, "weights_")


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"coupling": "abc"}, "coupling"),
        ({"coupling": [1j] * 7}, "coupling"),
        ({"coupling": np.array([object()] * 6)}, "coupling"),
        ({"coupling": np.full(6, "a")}, "coupling"),
        ({"coupling": np.ones(6, dtype=complex)}, "coupling"),
        ({"coupling": [10**400] * 6}, "coupling"),
        ({"slowdown": None}, "slowdown"),
        ({"slowdown": "2"}, "slowdown"),
        ({"slowdown": np.ones(2)}, "slowdown"),
        ({"slowdown": 1j}, "slowdown"),
        ({"slowdown": True}, "slowdown"),
        ({"phase_error": "ab"}, "phase_error"),
        ({"phase_error": [1j, 0.0]}, "phase_error"),
        ({"phase_error": np.array(["a", "b"])}, "phase_error"),
        ({"phase_error": [10**400]}, "phase_error"),
        ({"dt": None}, "dt"),
        ({"dt": np.full(2, 0.002)}, "dt"),
        ({"dt": 1j}, "dt"),
    ],
)
def test_step_names_an_argument_of_the_wrong_type_and_keeps_the_state(template, kw, name):
    d = _running(template)
    kw = dict(kw)
    if "coupling" in kw and np.ndim(kw["coupling"]) == 1:
        kw["coupling"] = kw["coupling"][: d.n_dims_]
        if len(kw["coupling"]) < d.n_dims_:
            kw["coupling"] = list(kw["coupling"]) * d.n_dims_
            kw["coupling"] = kw["coupling"][: d.n_dims_]
    dt = kw.pop("dt", 0.002)
    _assert_rejected_and_unchanged(d, lambda dm: dm.step(dt, **kw), rf"^{name}: expected")


def test_a_fresh_run_refuses_dt_none_by_name():
    """dt=None on the first step was an AttributeError from inside the run (no plan yet)."""
    d = copy.deepcopy(JOINT)
    d.reset()
    with pytest.raises(ValueError, match=r"^dt: expected a finite number"):
        d.step(None)
    assert np.all(np.isfinite(d.step(0.002)[0]))


@pytest.mark.parametrize("r", [(1e300, 0.0, 0.0), (1e200, -1e200, 3e199), (1e154, 1e154, 0.0)])
def test_scalar_rotation_helpers_give_unit_quaternions_for_huge_rotation_vectors(r):
    from asm.quaternion import qexp_rotvec, qrotate4

    for q in (qexp_rotvec(*r), qrotate4(*r, 0.5, 0.5, 0.5, 0.5)):
        assert all(math.isfinite(v) for v in q)
        assert abs(math.sqrt(sum(v * v for v in q)) - 1.0) < 1e-12
    # along one axis the rescaled norm is exact: the rotation by r[0] (its sine and cosine
    # reduce the angle exactly); for other directions an ulp of |r| is any angle
    w, x, y, z = qexp_rotvec(r[0], 0.0, 0.0)
    want = (math.cos(0.5 * r[0]), math.sin(0.5 * r[0]), 0.0, 0.0)
    assert (w, x, y, z) == pytest.approx(want, abs=1e-15)  # to rounding of sin(.)/|r| * r


# --------------------------------------------------------------------------- issue 18: types
# Wrong types, shapes, NaN/inf and out-of-range values of every public control object's
# arguments: a ValueError whose message starts with the argument's name, never an error from
# inside numpy (AxisError, IndexError, ZeroDivisionError, OverflowError, "truth value of an
# array is ambiguous", "could not convert string to float").


def _object_array(values, shape):
    a = np.empty(len(values), dtype=object)
    for i, v in enumerate(values):
        a[i] = v
    return a.reshape(shape)


WRONG = {
    "str": "abc",
    "none": None,
    "complex": 1j,
    "object": object(),
    "huge_int": 10**400,
    "nested": [[1.0, 2.0], [3.0]],
}


def _vec(n, v):
    out = [0.0] * n
    out[0] = v
    return out


def _adapter_calls():
    from asm.admittance import apply_offsets, quat_exp, quat_multiply, quat_to_matrix, tool_error

    ad = AdmittanceAdapter()
    var = AdmittanceAdapter(variance_scaling="inverse")
    z3 = np.zeros(3)
    pose = np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    return [
        ("e_force", lambda v: ad.step(1e-3, v, z3)),
        ("e_force", lambda v: ad.step(1e-3, _vec(3, v), z3)),
        ("e_torque", lambda v: ad.step(1e-3, z3, _vec(3, v))),
        ("R", lambda v: ad.step(1e-3, z3, z3, 0.5 if v is None else v)),  # None: identity
        ("R", lambda v: ad.step(1e-3, z3, z3, _vec(4, v))),
        ("R", lambda v: ad.step(1e-3, z3, z3, _object_array(_vec(9, v), (3, 3)))),
        ("sigma", lambda v: var.step(1e-3, np.ones(3), z3, None, v)),
        ("sigma", lambda v: var.step(1e-3, np.ones(3), z3, None, _vec(6, v))),
        ("dt", lambda v: ad.step(v, z3, z3)),
        ("pose", lambda v: apply_offsets(_vec(7, v), z3, z3)),
        ("dp", lambda v: apply_offsets(pose, _vec(3, v), z3)),
        ("drot", lambda v: apply_offsets(pose, z3, _vec(3, v))),
        ("wrench_gen", lambda v: tool_error(_vec(6, v), np.zeros(6), [1, 0, 0, 0])),
        ("wrench_mes", lambda v: tool_error(np.zeros(6), _vec(6, v), [1, 0, 0, 0])),
        ("q", lambda v: tool_error(np.zeros(6), np.zeros(6), v)),
        ("rotvec", lambda v: quat_exp(v)),
        ("rotvec", lambda v: quat_exp(_vec(3, v))),
        ("a", lambda v: quat_multiply(v, [1, 0, 0, 0])),
        ("b", lambda v: quat_multiply([1, 0, 0, 0], _vec(4, v))),
        ("q", lambda v: quat_to_matrix(v)),
        ("q", lambda v: quat_to_matrix(_vec(4, v))),
    ]


def _coupling_calls():
    from asm.coupling import variance_shaped_error

    fc = ForceCoupling(channels=(0, 1, 5))
    fcs = ForceCoupling(variance_scaling="inverse")
    return [
        ("J", lambda v: fc(v, np.ones(6), np.zeros(6))),
        (
            "J",
            lambda v: fc(_object_array(_vec(42, v), (6, 7)), np.ones(6), 0 * J6[0, :6]),
        ),
        ("F", lambda v: fc(J6, v, np.zeros(6))),
        ("F", lambda v: fc(J6, _vec(6, v), np.zeros(6))),
        ("F_des", lambda v: fc(J6, np.zeros(6), _vec(6, v))),
        ("sigma", lambda v: fcs(J6, np.ones(6), np.zeros(6), v)),
        ("sigma", lambda v: fcs(J6, np.ones(6), np.zeros(6), _vec(6, v))),
        ("e", lambda v: variance_shaped_error(v, [1.0])),
        ("sigma", lambda v: variance_shaped_error([1.0], v)),
        ("F", lambda v: fc.error(v, np.zeros(6), 6)),
    ]


def _phase_calls():
    cs = CanonicalSystem(alpha_s=1.0)
    return [
        ("x", lambda v: cs.step(v, 0.01, 1.0)),
        ("dt", lambda v: cs.step(0.5, v, 1.0)),
        ("tau", lambda v: cs.step(0.5, 0.01, v)),
        ("error", lambda v: cs.step(0.5, 0.01, 1.0, error=[1.0, "e"] if v is None else v)),
        ("error", lambda v: cs.step(0.5, 0.01, 1.0, error=_vec(2, v))),
        ("slowdown", lambda v: cs.step(0.5, 0.01, 1.0, slowdown=v)),
        ("t", lambda v: cs.phase(v, 1.0)),
        ("t", lambda v: cs.phase(_vec(3, v), 1.0)),
        ("x", lambda v: cs.progress(v)),
        ("x", lambda v: cs.derivative(v, 1.0)),
    ]


def _learner_calls():
    il = IterativeOffsetLearner(n_basis=8, n_dims=3)
    s = np.linspace(0.0, 1.0, 20)
    return [
        ("s", lambda v: il(v)),
        ("s", lambda v: il(_vec(3, v))),
        ("s", lambda v: il.basis(v)),
        ("s", lambda v: il.update(v, np.ones((20, 3)))),
        ("offsets", lambda v: il.update(s, v)),
        ("offsets", lambda v: il.update(s, _object_array(_vec(60, v), (20, 3)))),
    ]


def _quaternion_calls():
    from asm import quaternion as Q

    one = [[1.0, 0.0, 0.0, 0.0]]
    return [
        ("p", lambda v: Q.qmul(v, one)),
        ("q", lambda v: Q.qmul(one, _vec(4, v))),
        ("q", lambda v: Q.qconj(v)),
        ("q", lambda v: Q.qlog(v)),
        ("r", lambda v: Q.qexp(v)),
        ("r", lambda v: Q.qexp(_vec(3, v))),
        ("g", lambda v: Q.rotation_error(v, one)),
        ("q", lambda v: Q.check_unit(v, "q")),
        ("q", lambda v: Q.make_continuous(v)),
        ("q0", lambda v: Q.slerp(v, one, [0.5])),
        ("q1", lambda v: Q.slerp(one, _vec(4, v), [0.5])),
        ("u", lambda v: Q.slerp(one, one, v)),
        ("q", lambda v: Q.qmatrix(v)),
        ("t", lambda v: Q.angular_velocity(v, np.tile(one, (5, 1)))),
    ]


CALLS = {
    "admittance": _adapter_calls,
    "coupling": _coupling_calls,
    "phase": _phase_calls,
    "learner": _learner_calls,
    "quaternion": _quaternion_calls,
}


@pytest.mark.parametrize("group", sorted(CALLS))
@pytest.mark.parametrize("kind", sorted(WRONG))
def test_every_control_input_of_the_wrong_type_is_named(group, kind):
    for name, call in CALLS[group]():
        with pytest.raises(ValueError, match=rf"^{name}\b"):
            call(WRONG[kind])


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
@pytest.mark.parametrize("group", sorted(CALLS))
@pytest.mark.parametrize("bad", BAD_FLOATS)
def test_every_non_finite_control_input_is_named(group, bad):
    skip = {("phase", "tau"), ("phase", "slowdown"), ("phase", "dt")}  # covered above
    for name, call in CALLS[group]():
        if (group, name) in skip:
            continue
        with pytest.raises(ValueError, match=rf"^{name}\b"):
            call(bad)


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"stiffness": 10**400}, "stiffness"),
        ({"damping": 1j}, "damping"),
        ({"mass": None}, "mass"),
        ({"rot_damping": 0.0}, "rot_damping"),  # zero mass and zero damping, rotational
        ({"wrench_on": np.array(["tool", "tool"])}, "wrench_on"),
        ({"variance_scaling": np.ones(2)}, "variance_scaling"),
        ({"sigma_ref": 10**400}, "sigma_ref"),
        ({"sigma_ref": "1"}, "sigma_ref"),
        ({"deadband_k": "2"}, "deadband_k"),
    ],
)
def test_admittance_constructor_names_wrong_types(kw, name):
    with pytest.raises(ValueError, match=rf"^{name}:"):
        AdmittanceAdapter(**kw)


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"K1": 10**400}, "K1"),
        ({"K1": 1j}, "K1"),
        ({"K2": None}, "K2"),
        ({"K2": True}, "K2"),
        ({"mapping": np.ones(2)}, "mapping"),
        ({"variance_scaling": np.ones(2)}, "variance_scaling"),
        ({"sigma_ref": 10**400}, "sigma_ref"),
        ({"channels": "ab"}, "channels"),
        ({"damping": "x"}, "damping"),
    ],
)
def test_force_coupling_constructor_names_wrong_types(kw, name):
    with pytest.raises(ValueError, match=rf"^{name}:"):
        ForceCoupling(**kw)


@pytest.mark.parametrize("cls", [DMP, CartesianDMP])
def test_a_phase_stopping_mode_that_is_not_a_string_is_named(cls):
    good = JOINT if cls is DMP else CART
    d = cls(n_basis=15, phase_stopping=np.array(["time", "phase"]))
    with pytest.raises(ValueError, match=r"^phase_stopping:"):
        d.fit(good.times_, good.rollout())


@pytest.mark.parametrize("kind", sorted(WRONG))
def test_admittance_step_with_a_wrong_type_keeps_its_state(kind):
    a = _stepped_adapter()
    twin = copy.deepcopy(a)
    before = _adapter_state(a)
    calls = [(1e-3, WRONG[kind], np.ones(3))]
    if WRONG[kind] is not None:  # R=None: no rotation
        calls.append((1e-3, np.ones(3), np.ones(3), WRONG[kind]))
    for args in calls:
        with pytest.raises(ValueError, match=r"^(e_force|R)\b"):
            a.step(*args)
    assert _adapter_state(a) == before
    ok = (1e-3, np.ones(3), np.ones(3), np.eye(3))
    for g, w in zip(a.step(*ok), twin.step(*ok), strict=True):
        assert np.array_equal(g, w)


def test_a_rotation_matrix_that_is_not_one_is_named_when_it_overflows_the_errors():
    a = _stepped_adapter()
    before = _adapter_state(a)
    with pytest.raises(ValueError, match=r"^R: expected a rotation matrix"):
        with np.errstate(over="ignore", invalid="ignore"):
            a.step(1e-3, np.ones(3), np.ones(3), np.full((3, 3), 1e308))
    assert _adapter_state(a) == before


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
@pytest.mark.parametrize("no_numba", [False, True])
def test_apply_offsets_names_a_zero_quaternion(no_numba, monkeypatch):
    from asm import _control_kernels as ck
    from asm.admittance import apply_offsets

    if no_numba:
        monkeypatch.setattr(ck, "apply_offsets", ck._SOURCES["apply_offsets"])
    with pytest.raises(ValueError, match=r"^pose: expected a non-zero quaternion"):
        apply_offsets(np.zeros(7), np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match=r"^pose, dp: the offset position overflows"):
        apply_offsets([1e308, 0, 0, 1, 0, 0, 0], [1e308, 0, 0], np.zeros(3))


@pytest.mark.parametrize("drot", [[1e300, 0.0, 0.0], [1e200, -1e200, 1e199], [4e9, 0, 0]])
def test_apply_offsets_and_quat_exp_give_unit_quaternions_for_huge_rotations(drot):
    from asm.admittance import apply_offsets, quat_exp

    out = apply_offsets([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0], np.zeros(3), drot)
    assert np.all(np.isfinite(out)) and abs(np.linalg.norm(out[3:]) - 1.0) < 1e-12
    q = quat_exp(drot)
    assert np.all(np.isfinite(q)) and abs(np.linalg.norm(q) - 1.0) < 1e-12


def test_learner_extrapolates_finitely_far_outside_its_progress_range():
    """Outside [0, 1] every basis function underflowed to 0 and the call returned 0/0 = NaN."""
    il = IterativeOffsetLearner(n_basis=25, n_dims=2)
    s = np.linspace(0.0, 1.0, 50)
    il.update(s, np.column_stack((s, 1.0 - 2.0 * s)))
    for far in (3.0, -5.0, 1e5):
        got = il(far)
        assert np.all(np.isfinite(got))
        # the nearest basis function's weights (the last one beyond 1, the first below 0)
        want = il.weights_[-1] if far > 1 else il.weights_[0]
        np.testing.assert_allclose(got, want, rtol=1e-9)
        np.testing.assert_allclose(il(np.array([far, 0.5]))[0], want, rtol=1e-9)
    with pytest.raises(ValueError, match=r"^s: expected"):
        il(1e300)
    with pytest.raises(ValueError, match=r"^offsets: expected values of magnitude"):
        il.update(s, np.full((50, 2), 1e300))


def test_canonical_system_refuses_a_phase_outside_zero_one():
    cs = CanonicalSystem()
    for x in (-0.1, 1.5, math.nan):
        with pytest.raises(ValueError, match=r"^x: expected a finite number in"):
            cs.step(x, 0.01, 1.0)
    assert cs.step(0.0, 0.01, 1.0) == 0.0  # the end of an infinitely long execution
    with pytest.raises(ValueError, match=r"^t: expected times >="):
        cs.phase(-1e300, 1.0)


# --------------------------------------------------------------------------- issue 18: numba cache
# The compiled kernels write numba's cache and a stamp into the package's __pycache__ at first
# use; parallel workers do it at once. Known answer: every worker succeeds with the same
# bits, the stamp is the SHA-1 of the quaternion helpers' source, no temporary file is left,
# and a later run loads the cache without writing anything.

_WORKER = """
import numpy as np
import asm
import asm._control_kernels as ck
from asm.admittance import AdmittanceAdapter, apply_offsets
ad = AdmittanceAdapter(mass=0.5)
pose = np.array([0.1, 0.2, 0.3, 1.0, 0.0, 0.0, 0.0])
out = []
for i in range(30):
    dp, dr = ad.step(1e-3, np.array([1.0, -0.5, 2.0]), np.array([0.1, 0.0, 0.2]), pose[3:])
    pose = apply_offsets(pose, dp, dr)
    out.extend(pose.tolist())
print(asm.__file__)
print(ck.AVAILABLE, type(ck.apply_offsets).__name__)
print(" ".join(float(v).hex() for v in out))
"""


def _package_copy(tmp_path):
    import shutil
    from pathlib import Path

    import asm

    root = tmp_path / "site"
    shutil.copytree(
        Path(asm.__file__).parent, root / "asm", ignore=shutil.ignore_patterns("__pycache__")
    )
    return root


def _workers(root, n, **env):
    """Start ``n`` interpreters on the copy at once; return their (returncode, stdout, stderr)."""
    import os
    import subprocess
    import sys

    full = {**os.environ, "PYTHONPATH": str(root), **env}
    full.pop("ASM_NO_NUMBA", None)
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", _WORKER],
            env=full,
            cwd=root,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for _ in range(n)
    ]
    done = [p.communicate(timeout=600) for p in procs]
    return [(p.returncode, out, err) for p, (out, err) in zip(procs, done, strict=True)]


def _assert_all_agree(results, root):
    assert all(rc == 0 for rc, _, _ in results), [e for rc, _, e in results if rc]
    outs = set()
    for _, out, err in results:
        lines = out.splitlines()
        assert lines[0].startswith(str(root)), err  # the copy was imported
        assert lines[1] == "True CPUDispatcher"  # compiled
        outs.add(lines[2])
    assert len(outs) == 1  # every worker computed the same bits
    return outs.pop()


def _snapshot_cache(folder):
    return {f.name: f.stat().st_mtime_ns for f in folder.iterdir()}


def _assert_consistent(folder, quaternion_file):
    import hashlib

    names = {f.name for f in folder.iterdir()}
    assert not [n for n in names if ".tmp" in n]  # no temporary file left behind
    stamp = (folder / "_control_kernels.deps").read_text()
    assert stamp == hashlib.sha1(quaternion_file.read_bytes()).hexdigest()
    for kernel in ("_admittance_step", "_apply_offsets"):
        mine = [n for n in names if n.startswith(f"_control_kernels.{kernel}-")]
        assert any(n.endswith(".nbi") for n in mine) and any(n.endswith(".nbc") for n in mine)


numba_only = pytest.mark.skipif(
    importlib.util.find_spec("numba") is None, reason="numba is not installed"
)


@pytest.mark.slow  # compiles two kernels 9 times in fresh interpreters: about 30 s
@numba_only
def test_four_workers_compiling_at_once_leave_a_consistent_cache(tmp_path):
    root = _package_copy(tmp_path)
    # the kernels cache outside the package (asm.numba_cache): here in a folder of the test
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "numba_cache")}
    quaternion_file = root / "asm" / "quaternion.py"
    # 1. a fresh cache, four workers at once
    want = _assert_all_agree(_workers(root, 4, **env), root)
    (cache,) = {p.parent for p in (tmp_path / "numba_cache").rglob("_control_kernels.deps")}
    _assert_consistent(cache, quaternion_file)
    assert not list((root / "asm").rglob("*.nbi"))  # nothing of numba's in the package
    # 2. a later worker loads it: the same bits and nothing written
    before = _snapshot_cache(cache)
    assert _assert_all_agree(_workers(root, 1, **env), root) == want
    assert _snapshot_cache(cache) == before
    # 3. the quaternion helpers change (numba would not notice): four workers at once drop
    #    the stale kernels once, under the lock, and agree
    quaternion_file.write_text(quaternion_file.read_text() + "\n# changed\n")
    assert _assert_all_agree(_workers(root, 4, **env), root) == want
    _assert_consistent(cache, quaternion_file)
    before = _snapshot_cache(cache)
    assert _assert_all_agree(_workers(root, 1, **env), root) == want
    assert _snapshot_cache(cache) == before


@pytest.mark.slow  # six fresh interpreters compiling: about 20 s
@numba_only
def test_a_package_folder_that_cannot_be_written_falls_back(tmp_path):
    """No __pycache__ can be made in the package (a file of that name stands in for a
    read-only folder, which root could still write): with NUMBA_CACHE_DIR the cache and its
    stamp go there; with no writable folder at all the kernels compile in memory."""
    root = _package_copy(tmp_path)
    (root / "asm" / "__pycache__").write_text("not a folder")
    elsewhere = tmp_path / "numba_cache"
    want = _assert_all_agree(_workers(root, 4, NUMBA_CACHE_DIR=str(elsewhere)), root)
    (folder,) = [p.parent for p in elsewhere.rglob("_control_kernels.deps")]
    _assert_consistent(folder, root / "asm" / "quaternion.py")
    # nothing writable anywhere: a file where every cache folder would go
    blocked = tmp_path / "blocked"
    blocked.write_text("")
    results = _workers(
        root, 2, NUMBA_CACHE_DIR=str(blocked / "x"), XDG_CACHE_HOME=str(blocked / "y")
    )
    assert _assert_all_agree(results, root) == want
    assert (root / "asm" / "__pycache__").read_text() == "not a folder"


def test_a_rollout_that_would_need_gigabytes_is_refused_by_name():
    """1e6 samples at tau = 1e-6 s need 1.5e8 sub-steps of 7 ns: the filter would hold ~50 GB
    and numpy's MemoryError would escape; the rollout names t instead."""
    from asm.dmp._discrete import ROLLOUT_WORK_MAX

    with pytest.raises(ValueError, match=r"^t: the rollout needs 150999849 sub-steps"):
        JOINT.rollout(t=np.linspace(0.0, 1.0, 10**6), tau=1e-6)
    assert ROLLOUT_WORK_MAX == 10**7
    # within the bound the same request at a longer tau runs
    assert np.all(np.isfinite(JOINT.rollout(t=np.linspace(0.0, 1.0, 1000), tau=1e-3)))


@pytest.mark.parametrize("template", [JOINT, CART], ids=["DMP", "CartesianDMP"])
def test_from_vector_refuses_a_goal_beyond_the_bound(template):
    v = template.to_vector()
    nw = template.weights_.size
    v[nw + 1] = 1e300
    with pytest.raises(ValueError, match=r"^v: expected a goal position"):
        template.from_vector(v)
    if template is CART:  # a huge goal quaternion is only normalised (no overflow warning)
        v = template.to_vector()
        v[-1] = 1e300
        with np.errstate(over="raise"):
            g = template.from_vector(v).goal_
        np.testing.assert_allclose(g[3:], [0.0, 0.0, 0.0, 1.0], atol=1e-300)


@pytest.mark.parametrize("bad", [1e999, -1, "x", None, 2.5])
def test_a_learner_state_with_a_bad_update_count_is_named(bad):
    """int(1e999) let an OverflowError out of the learner's loader."""
    il = IterativeOffsetLearner(n_basis=8, n_dims=3)
    arrays, meta = il._get_state()
    with pytest.raises(ValueError, match=r"^IterativeOffsetLearner state: n_updates: expected"):
        IterativeOffsetLearner._from_state(arrays, {**meta, "n_updates": bad})
    assert IterativeOffsetLearner._from_state(arrays, {**meta, "n_updates": 3}).n_updates_ == 3


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"variance_scaling": "bogus"}, "variance_scaling"),
        ({"variance_scaling": "inverse", "sigma_ref": -1.0}, "sigma_ref"),
        ({"deadband_k": -1.0}, "deadband_k"),
    ],
)
def test_variance_shaped_error_checks_its_options(kw, name):
    """An unknown variance_scaling used to be ignored silently (no scaling)."""
    from asm.coupling import variance_shaped_error

    with pytest.raises(ValueError, match=rf"^{name}:"):
        variance_shaped_error([1.0, 2.0], [0.5, 0.5], **kw)
    np.testing.assert_allclose(
        variance_shaped_error([2.0], [1.0], variance_scaling="inverse", sigma_ref=1.0), [1.0]
    )


@pytest.mark.parametrize("n_rows", [0, "6", 6.0, True, None])
def test_force_coupling_error_names_a_bad_row_count(n_rows):
    fc = ForceCoupling(channels=(0, 1, 5))
    with pytest.raises(ValueError, match=r"^n_rows: expected a positive integer"):
        fc.error(np.ones(6), np.zeros(6), n_rows)
    np.testing.assert_array_equal(fc.error(np.ones(6), np.zeros(6), 6), np.ones(3))


def test_from_vector_refuses_weights_that_loading_would_refuse():
    """Saving must never write what loading refuses: weights beyond WEIGHT_MAX (1e200)."""
    from asm.checks import WEIGHT_MAX

    v = JOINT.to_vector()
    v[0] = 1e250
    with pytest.raises(ValueError, match=r"^v: expected weights"):
        JOINT.from_vector(v)
    v[0] = 0.5 * WEIGHT_MAX
    assert JOINT.from_vector(v).weights_.flat[0] == 0.5 * WEIGHT_MAX
