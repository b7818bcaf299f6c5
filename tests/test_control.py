"""The fused control period (:class:`asm.control.AdmittanceLoop`) against its composition.

The fused kernel must equal, in one process, the public steps it replaces: the adapter's
``step`` with the tool orientation, the Cartesian DMP's ``step`` and ``apply_offsets``. Both
compute the same products in the same order, so the tolerance is that of the same
computation (rtol 1e-12), not of a simulation.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from asm.admittance import AdmittanceAdapter, apply_offsets, quat_to_matrix
from asm.control import AdmittanceLoop
from asm.dmp import CartesianDMP
from asm.ilc import IterativeOffsetLearner
from asm.quaternion import qexp

SAME = {"rtol": 1e-12, "atol": 1e-15}


def _dmp(**kw) -> CartesianDMP:
    t = np.linspace(0.0, 2.0, 201)
    p = np.stack([0.1 * np.sin(t), 0.05 * t, 0.2 - 0.03 * t**2], axis=1)
    q = qexp(0.5 * np.stack([0.3 * np.sin(t), 0.2 * t, -0.1 * t], axis=1))
    return CartesianDMP(n_basis=30, **kw).fit(t, np.hstack([p, q]))


def _adapter(variant: str) -> AdmittanceAdapter:
    if variant == "variance":
        return AdmittanceAdapter(variance_scaling="inverse", deadband_k=1.0)
    if variant == "mass_integral_saturating":
        return AdmittanceAdapter(mass=[0.5, 0.0, 0.2], integral_gain=0.01, max_offset=0.002)
    return AdmittanceAdapter()


def _feedforward():
    ilc = IterativeOffsetLearner(n_basis=5)
    s = np.linspace(0.0, 1.0, 50)
    ilc.update(s, np.outer(np.sin(3.0 * s), [1e-3, 0.0, -1e-3, 0.01, 0.0, 0.0]))
    return ilc


def _reference(adapter, dmp, dt, tcp, err, dt_dmp, ff, sigma):
    """The period written as the three public calls (the specification of the kernel)."""
    dp, drot = adapter.step(dt, err[:3], err[3:], quat_to_matrix(tcp[3:]), sigma=sigma)
    ad_off = np.concatenate([dp, drot])
    off = ad_off if ff is None else ad_off + ff
    pose, _, _ = dmp.step(dt_dmp)
    return apply_offsets(pose, off[:3], off[3:]), pose, off, ad_off


@pytest.mark.parametrize(
    "variant", ["plain", "feedforward", "variance", "mass_integral_saturating"]
)
def test_the_fused_period_equals_the_public_steps(variant):
    rng = np.random.default_rng(4)
    dt = 1e-3
    d_fused, d_ref = _dmp(), _dmp()
    d_fused.reset()
    d_ref.reset()
    a_fused, a_ref = _adapter(variant), _adapter(variant)
    loop = AdmittanceLoop(a_fused, d_fused, dt)
    assert loop.fused
    ilc = _feedforward() if variant == "feedforward" else None
    tcp = np.concatenate([[0.0, 0.0, 0.2], qexp(np.array([0.1, 0.0, 0.05]))])
    scale = 60.0 if variant == "mass_integral_saturating" else 5.0
    for i in range(300):
        err = rng.normal(size=6) * scale
        dt_dmp = dt / (1.0 + (i % 4))  # phase stopping: several intervals, several plans
        s = d_ref.progress
        ff = None if ilc is None else np.asarray(ilc(s), dtype=float)
        sigma = np.full(6, 1.0 + s) if variant == "variance" else None
        got = loop.step(tcp, err, dt_dmp, feedforward=ff, sigma=sigma)
        want = _reference(a_ref, d_ref, dt, tcp, err, dt_dmp, ff, sigma)
        for g, w in zip(got, want, strict=True):
            np.testing.assert_allclose(g, w, **SAME)
        tcp = got[0].copy()  # the loop closes on its own command
    assert a_fused.n_saturated_ == a_ref.n_saturated_
    if variant == "mass_integral_saturating":
        assert a_ref.n_saturated_ > 0  # the saturation branch was exercised
    np.testing.assert_allclose(a_fused.offset_, a_ref.offset_, **SAME)
    np.testing.assert_allclose(a_fused.velocity_, a_ref.velocity_, **SAME)
    np.testing.assert_allclose(a_fused.integral_, a_ref.integral_, **SAME)
    assert d_fused.phase == pytest.approx(d_ref.phase, rel=1e-12)
    assert d_fused.time == pytest.approx(d_ref.time, rel=1e-12)


def test_fused_false_is_the_composition_and_set_offset_takes_it():
    rng = np.random.default_rng(5)
    dmps = [_dmp(), _dmp()]
    for d in dmps:
        d.reset()
    loops = [
        AdmittanceLoop(AdmittanceAdapter(), dmps[0], 2e-3),
        AdmittanceLoop(AdmittanceAdapter(), dmps[1], 2e-3, fused=False),
    ]
    assert loops[0].fused and not loops[1].fused
    tcp = np.concatenate([[0.0, 0.0, 0.2], [1.0, 0.0, 0.0, 0.0]])
    for i in range(100):
        if i == 50:  # offsets on the DMP's output: the composition, in both
            for d in dmps:
                d.set_offset(np.array([0.01, 0.0, 0.0, 0.0, 0.0, 0.1]))
        err = rng.normal(size=6)
        a, b = (lp.step(tcp, err, 2e-3) for lp in loops)
        for g, w in zip(a, b, strict=True):
            np.testing.assert_allclose(g, w, **SAME)
    # the DMP's own pose carries the set_offset offset (dy = 1 cm along x)
    ref = _dmp()
    ref.reset()
    for _ in range(100):
        y, _, _ = ref.step(2e-3)
    np.testing.assert_allclose(a[1][0], y[0] + 0.01, rtol=1e-12)


def test_zero_error_gives_the_dmp_pose_and_no_offsets():
    d, ref = _dmp(), _dmp()
    d.reset()
    ref.reset()
    loop = AdmittanceLoop(AdmittanceAdapter(), d, 1e-3)
    tcp = np.concatenate([[0.0, 0.0, 0.2], [1.0, 0.0, 0.0, 0.0]])
    for _ in range(50):
        cmd, pose, off, ad_off = loop.step(tcp, np.zeros(6), 1e-3)
        y, _, _ = ref.step(1e-3)
    np.testing.assert_array_equal(off, 0.0)
    np.testing.assert_array_equal(ad_off, 0.0)
    np.testing.assert_allclose(pose, y, **SAME)
    np.testing.assert_allclose(cmd, y, **SAME)


def test_a_constant_world_error_gives_the_closed_form_offset():
    """First-order law d x' + k x = -e (sensor on the tool): x(t) = -e/k (1 - exp(-k t/d))."""
    k, dmp_ = 2000.0, _dmp()
    dmp_.reset()
    ad = AdmittanceAdapter(stiffness=k, damping=200.0, max_offset=1.0)
    loop = AdmittanceLoop(ad, dmp_, 1e-3)
    q = qexp(np.array([0.0, 0.0, math.pi / 4]))  # tool x -> world y
    tcp = np.concatenate([[0.0, 0.0, 0.2], q])
    for n in range(1, 41):
        _, _, off, _ = loop.step(tcp, np.array([3.0, 0.0, 0.0, 0.0, 0.0, 0.0]), 1e-3)
        want = -3.0 / k * (1.0 - math.exp(-k * n * 1e-3 / 200.0))
        np.testing.assert_allclose(off[:3], [0.0, want, 0.0], rtol=1e-12, atol=1e-17)


def test_bad_inputs_are_named_and_change_nothing():
    d = _dmp()
    d.reset()
    ad = AdmittanceAdapter()
    loop = AdmittanceLoop(ad, d, 1e-3)
    tcp = np.concatenate([[0.0, 0.0, 0.2], [1.0, 0.0, 0.0, 0.0]])
    loop.step(tcp, np.ones(6), 1e-3)
    before = (ad.offset_, ad.velocity_, d.phase, d.time)
    bad = np.ones(6)
    bad[4] = math.nan
    with pytest.raises(ValueError, match="e_torque"):
        loop.step(tcp, bad, 1e-3)
    with pytest.raises(ValueError, match="tcp"):
        loop.step(tcp[:6], np.ones(6), 1e-3)
    with pytest.raises(ValueError, match="error"):
        loop.step(tcp, np.ones(5), 1e-3)
    with pytest.raises(ValueError, match="feedforward"):
        loop.step(tcp, np.ones(6), 1e-3, feedforward=np.zeros(3))
    with pytest.raises(ValueError, match="dt"):
        loop.step(tcp, np.ones(6), -1.0)
    after = (ad.offset_, ad.velocity_, d.phase, d.time)
    np.testing.assert_array_equal(before[0], after[0])
    np.testing.assert_array_equal(before[1], after[1])
    assert before[2:] == after[2:]


def test_a_shaped_adapter_names_a_bad_error_too():
    d = _dmp()
    d.reset()
    loop = AdmittanceLoop(_adapter("variance"), d, 1e-3)
    tcp = np.concatenate([[0.0, 0.0, 0.2], [1.0, 0.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="error"):
        loop.step(tcp, np.ones(5), 1e-3, sigma=np.ones(6))
    with pytest.raises(ValueError, match="sigma"):
        loop.step(tcp, np.ones(6), 1e-3)  # the shaping needs the predicted deviation


def test_construction_is_checked():
    d = _dmp()

    class OwnStep(AdmittanceAdapter):
        def step(self, *args, **kwargs):  # an overridden law: the composition only
            return super().step(*args, **kwargs)

    assert not AdmittanceLoop(OwnStep(), d, 1e-3).fused
    with pytest.raises(ValueError, match="fused"):
        AdmittanceLoop(OwnStep(), d, 1e-3, fused=True)
    with pytest.raises(ValueError, match="dt"):
        AdmittanceLoop(AdmittanceAdapter(), d, 11.0)
    with pytest.raises(TypeError, match="adapter"):
        AdmittanceLoop(object(), d, 1e-3)
    with pytest.raises(ValueError, match="fused"):
        AdmittanceLoop(AdmittanceAdapter(), d, 1e-3, fused="yes")
