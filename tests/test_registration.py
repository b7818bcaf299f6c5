"""Landmark registration on the landing (asm.registration), against known event times.

Synthetic libraries whose true events are known: piecewise-linear warps are recovered
exactly, and a landing (a force step) that moves with the depth is predicted at a held-out
depth within one sample by the registered model, where plain LWR blends the two
neighbouring landings into two half steps.
"""

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.utils.estimator_checks import parametrize_with_checks

from asm import load, save
from asm.baselines import NearestDemoRegressor
from asm.lwr_rbf import LWRRBFRegressor
from asm.registration import (
    RegisteredRegressor,
    RegistrationWarning,
    detect_force_rise,
    detect_position_landing,
    landmark_register,
    landmark_warp,
)
from asm.registry import make_model
from asm.table import stack_table
from tests.test_estimator_checks_lwr import _TABLE_CHECKS

N = 201  # samples per recording: one sample is 0.005 in s
S = np.linspace(0.0, 1.0, N)
DEPTHS = (0.04, 0.06, 0.08, 0.10, 0.12, 0.14, 0.16)  # the library (m)
STEP = 2.5  # the landing: Fz steps up by this (N)


def landing(depth):
    """True landing phase: 0.80 at 4 cm to 0.95 at 16 cm (linear in the depth)."""
    return 0.80 + 1.25 * (depth - 0.04)


def wrench(depth, s):
    """Two channels: a lateral force, and Fz = friction growing with s + the landing step."""
    fz = 0.5 + 4.0 * depth * s + np.where(s >= landing(depth), STEP, 0.0)
    return np.column_stack([np.sin(3.0 * s) * depth, fz])


@pytest.fixture(scope="module")
def library():
    return stack_table([[h] for h in DEPTHS], [S] * len(DEPTHS), [wrench(h, S) for h in DEPTHS])


def rise_samples(p, e):
    """Samples strictly between 20 % and 80 % of a step near phase ``e`` (+- 8 samples)."""
    i = int(np.searchsorted(S, e))
    w, lo, hi = p[i - 8 : i + 9], p[i - 8], p[i + 8]
    return int(np.sum((w > lo + 0.2 * (hi - lo)) & (w < lo + 0.8 * (hi - lo))))


# ----------------------------------------------------------------------------- detectors
def test_the_detector_finds_a_piecewise_linear_rise_exactly_and_ignores_earlier_spikes():
    s = np.linspace(0.0, 1.0, 137)  # the rise's midpoint 0.8731 is no sample
    f = 0.4 + 3.0 * np.clip((s - 0.8531) / 0.04, 0.0, 1.0)
    f += np.where(np.abs(s - 0.3) < 0.01, 9.0, 0.0)  # a jam: larger than the landing
    assert detect_force_rise(s, f) == pytest.approx(0.8731, abs=1e-12)
    assert detect_force_rise(s, f, fraction=0.25) == pytest.approx(0.8631, abs=1e-12)
    assert np.isnan(detect_force_rise(s, 1.0 - s))  # it ends at its lowest: no landing


def test_noise_alone_is_no_landing():
    rng = np.random.default_rng(0)
    f = -2.0 - 3.0 * S + 0.2 * rng.standard_normal(N)  # friction growing, with sensor noise
    assert np.isnan(detect_force_rise(S, f))  # a rise of a few noise sigmas, below 1 N
    assert 0 < detect_force_rise(S, f, min_rise=0.0) < 1  # what min_rise guards against
    with pytest.raises(ValueError, match=r"^min_rise: expected a force >= 0"):
        detect_force_rise(S, f, min_rise=-1.0)


def test_the_position_landmark_is_the_first_sample_near_the_final_position():
    z = 0.25 - 0.1 * np.minimum(S / 0.9, 1.0)  # arrives at s = 0.9, then stays
    assert detect_position_landing(S, z, tolerance=1e-3) == pytest.approx(0.895)


def test_the_landing_phases_of_a_library_of_recordings():
    from asm.registration import library_event_phases
    from asm.synthetic import make_insertion_like_demonstrations, minimum_jerk

    lib = make_insertion_like_demonstrations([0.05, 0.1], n_samples=400)
    for d, e in zip(lib, library_event_phases(lib, by="position"), strict=True):
        s = d.progress  # tool z = 0.3 - depth m(s): within 1 mm of the end where this holds
        assert e == s[np.flatnonzero(d.params["depth"] * (1 - minimum_jerk(s)) <= 1e-3)[0]]
    assert np.isnan(library_event_phases(lib)).all()  # its Fz falls to the end: no landing
    with pytest.raises(ValueError, match=r"^by: expected one of \('force', 'onset', 'release'"):
        library_event_phases(lib, by="time")


# ----------------------------------------------------------------------------- the warps
def test_piecewise_linear_warps_are_recovered_exactly():
    """Recordings g(w_i(s)) of one template g under known warps register onto g."""
    m = np.array([0.3, 0.9])  # the template's events

    def template(u):  # ramps centred on both events, linear between the samples around them
        return np.clip((u - 0.25) / 0.1, 0, 1) + 2 * np.clip((u - 0.85) / 0.1, 0, 1)

    events = np.array([[0.25, 0.87], [0.3, 0.9], [0.35, 0.93]])  # on the grid of S
    truth = [np.interp(S, np.r_[0, e, 1], np.r_[0, m, 1]) for e in events]
    u, targets = landmark_register([S] * 3, events)
    np.testing.assert_allclose(targets, events.mean(axis=0), rtol=0, atol=1e-15)
    np.testing.assert_allclose(targets, m, rtol=0, atol=1e-15)
    for ui, ti in zip(u, truth, strict=True):
        np.testing.assert_allclose(ui, ti, rtol=0, atol=1e-15)
        np.testing.assert_allclose(template(ui), template(ti), rtol=0, atol=1e-12)
    # the estimator, its events given by a callable, finds the same warps and phases
    y = np.concatenate([template(t)[:, None] for t in truth])
    X = np.column_stack([np.repeat([1.0, 2.0, 3.0], N), np.tile(S, 3)])

    def both(s, yy):
        half = int(0.6 * N)
        first, second = (s[:half], yy[:half, 0]), (s[half:], yy[half:, 0])
        return [detect_force_rise(*first), detect_force_rise(*second)]

    reg = RegisteredRegressor(base=NearestDemoRegressor(), event=both, warp="lwr").fit(X, y)
    np.testing.assert_allclose(reg.event_phases_, events, rtol=0, atol=1e-12)
    np.testing.assert_allclose(reg.target_phases_, m, rtol=0, atol=1e-12)
    np.testing.assert_allclose(reg.predict_events([2.0]), m, rtol=0, atol=1e-12)
    np.testing.assert_allclose(reg.registered_progress([3.0], S), truth[2], rtol=0, atol=1e-12)


# ----------------------------------------------------------------------------- the landing
def test_a_held_out_landing_is_predicted_within_one_sample_where_lwr_blends(library):
    X, y = library
    reg = RegisteredRegressor(base=LWRRBFRegressor(n_basis=80), channel=1, warp="lwr").fit(X, y)
    lwr = LWRRBFRegressor(n_basis=80).fit(X, y)
    h, one = 0.13, 1.0 / (N - 1)  # held out: between the landings 0.900 (12 cm), 0.925 (14 cm)
    assert reg.predict_events([h])[0] == pytest.approx(landing(h), abs=one)
    p_reg, p_lwr = reg.profile([h])(S)[:, 1], lwr.profile([h])(S)[:, 1]
    assert detect_force_rise(S, p_reg) == pytest.approx(landing(h), abs=one)
    # registered: a step as sharp as the basis allows; LWR: a ramp over the neighbours' gap
    assert rise_samples(p_reg, landing(h)) <= 2
    assert rise_samples(p_lwr, landing(h)) >= max(4, 2 * rise_samples(p_reg, landing(h)))
    # the blend: halfway between the neighbours' landings LWR holds half a step
    for s_q, landed in ((landing(h) - 0.006, False), (landing(h) + 0.006, True)):
        friction = 0.5 + 4.0 * h * s_q
        assert reg.profile([h])(s_q)[1] - friction == pytest.approx(STEP * landed, abs=0.5)
        assert lwr.profile([h])(s_q)[1] - friction == pytest.approx(STEP / 2, abs=0.5)


# ----------------------------------------------------------------------------- estimator
def test_clone_get_params_and_set_params_of_the_base():
    reg = RegisteredRegressor(base=LWRRBFRegressor(n_basis=8), fraction=0.3, warp="linear")
    twin = clone(reg)
    assert twin.get_params()["base__n_basis"] == 8
    assert {k: v for k, v in twin.get_params(deep=False).items() if k != "base"} == {
        k: v for k, v in reg.get_params(deep=False).items() if k != "base"
    }
    twin.set_params(base__n_basis=12, channel=0)
    assert (twin.base.n_basis, twin.channel, reg.base.n_basis) == (12, 0, 8)
    assert type(make_model("lwr-registered")) is RegisteredRegressor


def test_the_base_is_cloned_and_predict_agrees_with_profile(library):
    X, y = library
    base = LWRRBFRegressor(n_basis=30)
    reg = RegisteredRegressor(base=base, channel=1).fit(X, y)
    assert not hasattr(base, "n_recordings_") and reg.base_ is not base
    q = np.column_stack([np.full(N, 0.11), S])
    np.testing.assert_array_equal(reg.predict(q), reg.profile([0.11])(S))
    scalar = np.array([reg.profile([0.11])(float(v)) for v in S[::20]])
    np.testing.assert_allclose(scalar, reg.profile([0.11])(S[::20]), rtol=0, atol=1e-12)
    mean, std = reg.predict(q, return_std=True)
    np.testing.assert_array_equal(mean, reg.predict(q))
    assert np.all(std >= 0)
    with pytest.raises(ValueError, match=r"^s: expected progress in"):
        reg.profile([0.11])(1.5)
    with pytest.raises(ValueError, match=r"^s: "):
        reg.profile([0.11])(np.array([0.2, np.nan]))


def test_the_linear_warp_and_the_lwr_warp_agree_on_linear_landings(library):
    X, y = library
    found = {}
    for warp in ("lwr", "linear"):
        reg = RegisteredRegressor(base=LWRRBFRegressor(n_basis=30), channel=1, warp=warp).fit(X, y)
        found[warp] = [reg.predict_events([h])[0] for h in (0.05, 0.13, 0.15)]
        for h, e in zip((0.05, 0.13, 0.15), found[warp], strict=True):
            assert e == pytest.approx(landing(h), abs=1.0 / (N - 1))  # the step's mid-sample
    np.testing.assert_allclose(found["lwr"], found["linear"], rtol=0, atol=0.5 / (N - 1))


def test_the_latest_warp_lands_where_a_blend_of_the_neighbours_motions_lands(library):
    """A positive blend of paths reaches the blended bottom when its last path has landed."""
    X, y = library
    reg = RegisteredRegressor(base=LWRRBFRegressor(n_basis=30), channel=1).fit(X, y)
    assert reg.warp == "latest"  # the default
    later = reg.event_phases_[DEPTHS.index(0.14), 0]  # 13 cm blends 12 and 14 cm
    assert reg.predict_events([0.13])[0] == later
    z = [0.25 - h * np.minimum(S / landing(h), 1.0) for h in (0.12, 0.14)]  # tool z (m)
    blend = 0.5 * (z[0] + z[1])
    assert detect_position_landing(S, blend, tolerance=1e-9) == pytest.approx(landing(0.14))
    assert later == pytest.approx(landing(0.14), abs=1.0 / (N - 1))


def test_save_and_load_predict_the_same(library, tmp_path):
    X, y = library
    reg = RegisteredRegressor(base=LWRRBFRegressor(n_basis=30), channel=1).fit(X, y)
    save(reg, tmp_path / "reg.npz")
    back = load(tmp_path / "reg.npz")
    q = np.column_stack([np.full(N, 0.13), S])
    np.testing.assert_array_equal(back.predict(q), reg.predict(q))
    assert back.base.get_params() == reg.base_.get_params()
    callable_event = RegisteredRegressor(event=lambda s, yy: [0.5], channel=1).fit(X, y)
    with pytest.raises(ValueError, match=r"event=.*cannot be saved"):
        save(callable_event, tmp_path / "callable.npz")


def test_a_recording_without_a_landing_enters_unregistered(library):
    X, y = library
    y = y.copy()
    last = X[:, 0] == 0.16
    y[last, 1] = 3.0 - S  # no rise
    with pytest.warns(RegistrationWarning, match=r"not found in recording\(s\) \[6\] of 7"):
        reg = RegisteredRegressor(base=LWRRBFRegressor(n_basis=30), channel=1).fit(X, y)
    assert reg.detected_.tolist() == [True] * 6 + [False]
    np.testing.assert_array_equal(reg.event_phases_[6], reg.target_phases_)
    y[:, 1] = np.tile(3.0 - S, len(DEPTHS))  # no recording lands
    with pytest.warns(RegistrationWarning, match=r"the registration is the identity"):
        flat = RegisteredRegressor(base=LWRRBFRegressor(n_basis=30), channel=1).fit(X, y)
    assert flat.target_phases_.shape == (0,)
    ref = LWRRBFRegressor(n_basis=30).fit(X, y)
    np.testing.assert_array_equal(flat.profile([0.13])(S), ref.profile([0.13])(S))


BAD = [
    ({"base": "lwr"}, "^base: expected a sensory model"),
    ({"event": "landing"}, "^event: expected one of"),
    ({"channel": 2}, "^channel: expected a column index of y's 2 channel"),
    ({"channel": 1.0}, "^channel: expected a column index"),
    ({"sign": 0}, "^sign: expected 1 or -1"),
    ({"fraction": 1.5}, r"^fraction: expected a number in \(0, 1\)"),
    ({"warp": "cubic"}, "^warp: expected one of"),
    ({"min_rise": "1 N"}, "^min_rise: expected a force"),
    ({"warp_bandwidth": -1.0}, "^warp_bandwidth: "),
]


@pytest.mark.parametrize(("kwargs", "message"), BAD, ids=[next(iter(k)) for k, _ in BAD])
def test_bad_arguments_are_named(kwargs, message, library):
    X, y = library
    with pytest.raises(ValueError, match=message):
        RegisteredRegressor(**{"channel": 1, **kwargs}).fit(X, y)


def test_bad_arguments_of_the_functions_are_named():
    with pytest.raises(ValueError, match=r"^events: expected strictly increasing phases"):
        landmark_warp(S, [0.9, 0.3], [0.3, 0.9])
    with pytest.raises(ValueError, match=r"^targets: expected 1 phases to match events"):
        landmark_warp(S, [0.5], [0.3, 0.9])
    with pytest.raises(ValueError, match=r"^s: "):
        landmark_warp(S + 1.0, [0.5], [0.4])
    with pytest.raises(ValueError, match=r"^force: expected 201 samples to match s"):
        detect_force_rise(S, S[:-1])
    with pytest.raises(ValueError, match=r"^tolerance: expected a positive distance"):
        detect_position_landing(S, S, tolerance=0.0)
    with pytest.raises(ValueError, match=r"^events: expected shape \(2, K\)"):
        landmark_register([S, S], np.zeros((3, 1)))


def test_the_insertion_method_uses_the_lwr_method_as_its_base():
    from sim.insertion.methods import METHODS, make_method_model

    assert "lwr-registered" in METHODS
    model = make_method_model("lwr-registered")
    assert isinstance(model, RegisteredRegressor)
    assert model.base.get_params() == make_method_model("lwr").get_params()
    custom = make_method_model("lwr-registered", LWRRBFRegressor(n_basis=7))
    assert custom.base.n_basis == 7


# ----------------------------------------------------------------------------- scikit-learn
#: the checks whose random X is no estimator table (the LWR's list, the same reason)
_NOT_A_TABLE = _TABLE_CHECKS


def _expected_failed(estimator):
    reason = "sklearn's random X is not an estimator table (last column s leaves [0, 1])"
    return dict.fromkeys(_NOT_A_TABLE, reason) | {"check_fit2d_1feature": reason}


@parametrize_with_checks(
    [RegisteredRegressor(base=LWRRBFRegressor(n_basis=5), channel=0)],
    expected_failed_checks=_expected_failed,
)
def test_sklearn_compatible(estimator, check):
    check(estimator)
