"""The contact's onset and release as landmarks (asm.registration), against known event times.

Synthetic forces whose contacts start and end at known phases, piecewise linear between the
samples so that the interpolated crossings are exact; a library whose contact moves with the
task parameter, registered on both events, predicts them at a held-out parameter within one
sample.
"""

import numpy as np
import pytest

from asm import load, save
from asm.data import Demonstration, DemonstrationLibrary
from asm.lwr_rbf import LWRRBFRegressor
from asm.registration import (
    EVENTS,
    RegisteredRegressor,
    detect_contact_onset,
    detect_contact_release,
    library_event_phases,
)
from asm.table import stack_table

N = 201
S = np.linspace(0.0, 1.0, N)
ONE = 1.0 / (N - 1)  # one sample in s
PARAMS = (1.0, 2.0, 3.0, 4.0, 5.0)


def contact(s, onset, release, peak=6.0, ramp=0.02):
    """|F|: linear ramps of width ``ramp`` centred on ``onset`` (up) and ``release`` (down).

    The level halfway (``peak / 2``) is crossed exactly at ``onset`` on the way up and at
    ``release`` on the way down.
    """
    up = np.clip((s - onset) / ramp + 0.5, 0.0, 1.0)
    down = np.clip((release - s) / ramp + 0.5, 0.0, 1.0)
    return peak * up * down


def truth(h):
    """The known events of the library: onset 0.2 ... 0.3, release 0.6 ... 0.8 over h = 1 ... 5."""
    return 0.175 + 0.025 * h, 0.55 + 0.05 * h


def wrench(h, s):
    """Fx, Fy, Fz of a push along a direction that turns with h: the magnitude is the contact."""
    m = contact(s, *truth(h))
    a = 0.3 * h
    return np.column_stack([m * np.cos(a) * 0.6, m * np.sin(a) * 0.6, -0.8 * m])


@pytest.fixture(scope="module")
def library():
    return stack_table([[h] for h in PARAMS], [S] * len(PARAMS), [wrench(h, S) for h in PARAMS])


def test_onset_and_release_of_a_piecewise_linear_contact_are_exact():
    s = np.linspace(0.0, 1.0, 997)  # 0.3131 and 0.7017 are no samples; 20 samples a ramp
    F = contact(s, 0.3131, 0.7017)
    assert detect_contact_onset(s, F) == pytest.approx(0.3131, abs=1e-12)
    assert detect_contact_release(s, F) == pytest.approx(0.7017, abs=1e-12)
    # a quarter of the peak is crossed a quarter of the ramp (0.02) earlier / later
    assert detect_contact_onset(s, F, fraction=0.25) == pytest.approx(0.3131 - 0.005, abs=1e-12)
    assert detect_contact_release(s, F, fraction=0.25) == pytest.approx(0.7017 + 0.005, abs=1e-12)
    # three components: the Euclidean norm of each row is the magnitude
    W = wrench(2.0, s)
    np.testing.assert_allclose(np.linalg.norm(W, axis=1), contact(s, *truth(2.0)), atol=1e-12)
    assert detect_contact_onset(s, W) == pytest.approx(truth(2.0)[0], abs=1e-12)
    assert detect_contact_release(s, W) == pytest.approx(truth(2.0)[1], abs=1e-12)
    assert detect_contact_release(s, -F) == pytest.approx(0.7017, abs=1e-12)  # |F| of one axis


def test_a_spike_below_the_level_is_no_onset_and_missing_events_are_nan():
    F = contact(S, 0.4, 0.7)
    spiked = F.copy()
    spiked[20] = 2.5  # below half the 6 N peak
    assert detect_contact_onset(S, spiked) == pytest.approx(0.4, abs=1e-12)
    assert detect_contact_release(S, spiked) == pytest.approx(0.7, abs=1e-12)
    to_the_end = contact(S, 0.4, 2.0)  # the press lasts to the end: no release
    assert detect_contact_onset(S, to_the_end) == pytest.approx(0.4, abs=1e-12)
    assert np.isnan(detect_contact_release(S, to_the_end))
    assert np.isnan(detect_contact_onset(S, contact(S, -1.0, 0.7)))  # starts in contact
    assert np.isnan(detect_contact_onset(S, 0.15 * F))  # peaks at 0.9 N, below min_rise 1 N
    assert detect_contact_onset(S, 0.15 * F, min_rise=0.5) == pytest.approx(0.4, abs=1e-12)


def test_the_registered_model_learns_where_the_contact_starts_and_ends(library):
    X, y = library
    reg = RegisteredRegressor(
        base=LWRRBFRegressor(n_basis=60), event=("onset", "release"), warp="lwr"
    ).fit(X, y)
    np.testing.assert_allclose(reg.event_phases_, [truth(h) for h in PARAMS], atol=1e-12)
    np.testing.assert_allclose(reg.target_phases_, truth(3.0), atol=1e-12)  # the mean
    h = 3.5  # held out
    np.testing.assert_allclose(reg.predict_events([h]), truth(h), atol=ONE)
    m = np.linalg.norm(reg.profile([h])(S), axis=1)
    assert detect_contact_onset(S, m) == pytest.approx(truth(h)[0], abs=ONE)
    assert detect_contact_release(S, m) == pytest.approx(truth(h)[1], abs=ONE)


def test_events_in_a_tuple_are_saved_and_loaded(library, tmp_path):
    X, y = library
    reg = RegisteredRegressor(base=LWRRBFRegressor(n_basis=20), event=("onset", "release"))
    reg.fit(X, y)
    save(reg, tmp_path / "reg.npz")
    back = load(tmp_path / "reg.npz")
    q = np.column_stack([np.full(N, 2.5), S])
    np.testing.assert_array_equal(back.predict(q), reg.predict(q))
    assert tuple(back.event) == ("onset", "release")


def test_library_event_phases_finds_onset_and_release():
    demos = [
        Demonstration(
            2.0 * S, np.zeros((N, 1)), np.hstack([wrench(h, S), np.zeros((N, 3))]), params={"h": h}
        )
        for h in (1.0, 4.0)
    ]
    lib = DemonstrationLibrary(demos)
    np.testing.assert_allclose(library_event_phases(lib, by="onset"), [0.2, 0.275], atol=1e-12)
    np.testing.assert_allclose(library_event_phases(lib, by="release"), [0.6, 0.75], atol=1e-12)


@pytest.mark.parametrize(
    "event", ["contact", ("onset", "landing"), (), ("onset", "dtw"), 3], ids=repr
)
def test_bad_events_are_named(event, library):
    X, y = library
    assert "release" in EVENTS and "onset" in EVENTS
    with pytest.raises(ValueError, match=r"^event: expected one of"):
        RegisteredRegressor(event=event).fit(X, y)


def test_bad_arguments_of_the_contact_detectors_are_named():
    with pytest.raises(ValueError, match=r"^force: expected finite values of shape \(201,\)"):
        detect_contact_onset(S, S[:-1])
    with pytest.raises(ValueError, match=r"^fraction: expected a number in \(0, 1\)"):
        detect_contact_release(S, S, fraction=1.0)
    with pytest.raises(ValueError, match=r"^min_rise: expected a force >= 0"):
        detect_contact_onset(S, S, min_rise=-1.0)
