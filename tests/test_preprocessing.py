"""Preprocessing (asm.preprocessing): known answers and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from asm.data import Demonstration, DemonstrationLibrary
from asm.preprocessing import (
    drop_channels,
    lowpass,
    moving_average,
    resample,
    segment_contact,
    select_channels,
    subtract_reference,
)


def _demo(t, wrench, motion=None, **kw):
    if motion is None:
        motion = np.column_stack([np.sin(t), 0.5 * t])
    return Demonstration(t, motion, wrench, **kw)


def _quats(omega, t):
    rate = np.linalg.norm(omega)
    half = 0.5 * rate * t
    return np.column_stack([np.cos(half), np.sin(half)[:, None] * (omega / rate)])


# ----------------------------------------------------------------------------- resample


def test_resample_keeps_linear_signals_exact():
    rng = np.random.default_rng(0)
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.001, 0.004, size=400))])
    a = np.array([1.0, -2.0, 0.5, 3.0, 0.0, -1.0])
    b = np.array([0.1, 0.2, -0.3, 0.0, 5.0, 1.0])
    wrench = b + t[:, None] * a
    motion = np.column_stack([2 * t - 1, -t])
    d = _demo(t, wrench, motion, params={"depth": 0.1}, metadata={"note": "x"})
    r = resample(d, rate=500.0)
    k = int(np.floor(d.duration * 500.0 + 1e-9))
    assert r.n_samples == k + 1
    np.testing.assert_allclose(np.diff(r.t), 1 / 500.0, rtol=1e-9)
    np.testing.assert_allclose(r.wrench, b + r.t[:, None] * a, atol=1e-12)
    np.testing.assert_allclose(r.motion, np.column_stack([2 * r.t - 1, -r.t]), atol=1e-12)
    assert r.params == {"depth": 0.1}
    assert r.metadata["note"] == "x"
    assert r.metadata["preprocessing"] == [{"op": "resample", "rate_hz": 500.0}]
    # the original is untouched
    assert d.n_samples == 401 and "preprocessing" not in d.metadata
    # evenly spaced over the whole recording, ends included
    r2 = resample(d, n_samples=50)
    assert r2.t[0] == t[0] and r2.t[-1] == t[-1]
    np.testing.assert_allclose(r2.wrench, b + r2.t[:, None] * a, atol=1e-12)
    # resampling at the original stamps returns the original samples exactly
    r3 = resample(d, t=d.t)
    np.testing.assert_array_equal(r3.wrench, d.wrench)
    np.testing.assert_array_equal(r3.motion, d.motion)


def test_resample_slerps_quaternions_exactly_for_constant_rate():
    omega = np.array([0.3, 1.1, -0.7])
    t = np.linspace(0.0, 2.0, 41)  # 50 ms steps, 2.7 degrees per step
    pose = np.hstack([np.column_stack([t, t, t]), _quats(omega, t)])
    d = Demonstration(t, pose, np.zeros((41, 6)), kind="cartesian")
    t_new = np.linspace(0.0, 2.0, 333)
    r = resample(d, t=t_new)
    np.testing.assert_allclose(r.quaternions, _quats(omega, t_new), atol=1e-12)
    np.testing.assert_allclose(r.positions, np.column_stack([t_new] * 3), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(r.quaternions, axis=1), 1.0, atol=1e-14)
    # linear interpolation of the quaternion components would not be exact
    lin = np.column_stack([np.interp(t_new, t, pose[:, 3 + j]) for j in range(4)])
    assert np.max(np.abs(lin - _quats(omega, t_new))) > 1e-5
    np.testing.assert_allclose(r.velocities[:, 3:], np.tile(omega, (333, 1)), atol=1e-9)


def test_resample_interpolates_recorded_velocities_and_library():
    t = np.linspace(0, 1, 11)
    d = Demonstration(t, 2 * t, np.zeros((11, 6)), velocities=np.full(11, 2.0))
    r = resample(d, n_samples=21)
    assert r.has_velocities
    np.testing.assert_allclose(r.velocities, 2.0)
    lib = DemonstrationLibrary([d, d.replace(params={})])
    rl = resample(lib, rate=40.0)
    assert isinstance(rl, DemonstrationLibrary) and all(x.n_samples == 41 for x in rl)


def test_resample_bad_input():
    t = np.linspace(0, 1, 11)
    d = _demo(t, np.zeros((11, 6)))
    with pytest.raises(ValueError, match="exactly one"):
        resample(d)
    with pytest.raises(ValueError, match="exactly one"):
        resample(d, 10.0, n_samples=5)
    with pytest.raises(ValueError, match=r"rate: expected a finite number in \(0, inf\)"):
        resample(d, -1.0)
    with pytest.raises(ValueError, match=r"rate: expected a finite number in \(0, inf\)"):
        resample(d, np.nan)
    with pytest.raises(ValueError, match=r"rate: 0\.5 Hz gives fewer"):
        resample(d, 0.5)
    with pytest.raises(ValueError, match="does not extrapolate"):
        resample(d, t=[0.0, 0.5, 1.5])
    with pytest.raises(ValueError, match="strictly increasing"):
        resample(d, t=[0.0, 0.5, 0.5])
    with pytest.raises(ValueError, match="t: expected finite"):
        resample(d, t=[0.0, np.nan])
    with pytest.raises(ValueError, match="n_samples"):
        resample(d, n_samples=1)
    with pytest.raises(ValueError, match="demo: expected a Demonstration"):
        resample(np.zeros((3, 6)), 10.0)


# ----------------------------------------------------------------------------- lowpass


def test_lowpass_attenuates_high_and_keeps_low_frequency():
    fs, T = 1000.0, 4000
    t = np.arange(T) / fs
    low = np.sin(2 * np.pi * 2.0 * t)  # 2 Hz
    high = 0.5 * np.sin(2 * np.pi * 150.0 * t)  # 150 Hz
    wrench = np.column_stack([low + high] * 6)
    d = _demo(t, wrench)
    f = lowpass(d, cutoff_hz=20.0, order=2)
    mid = slice(500, -500)  # away from the ends
    # squared Butterworth magnitude: 1/(1+(f/fc)^4): 2 Hz -> 0.9999, 150 Hz -> 3.2e-4
    g_low = 1 / (1 + (2.0 / 20.0) ** 4)
    g_high = 1 / (1 + (150.0 / 20.0) ** 4)
    np.testing.assert_allclose(f.wrench[mid, 0], g_low * low[mid], atol=3 * g_high * 0.5 + 1e-4)
    residual = f.wrench[mid, 0] - g_low * low[mid]
    assert np.max(np.abs(residual)) < 0.5 * 1e-3  # the 0.5 N 150 Hz component is gone
    # zero phase: the low sine is not delayed (cross-correlation peak at lag 0)
    xc = np.correlate(f.wrench[mid, 0], low[mid], mode="full")
    assert np.argmax(xc) == len(low[mid]) - 1
    np.testing.assert_array_equal(f.motion, d.motion)
    assert f.metadata["preprocessing"][-1]["op"] == "lowpass"


def test_lowpass_matches_its_documented_gain_at_cutoff():
    fs = 500.0
    t = np.arange(5000) / fs
    fc = 25.0
    x = np.sin(2 * np.pi * fc * t)
    f = lowpass(_demo(t, np.column_stack([x] * 6)), fc, order=3)
    amp = np.max(np.abs(f.wrench[1000:-1000, 0]))
    assert amp == pytest.approx(0.5, abs=5e-3)  # -6 dB: forward-backward


def test_lowpass_bad_input():
    t = np.arange(200) / 100.0
    d = _demo(t, np.zeros((200, 6)))
    with pytest.raises(ValueError, match=r"cutoff_hz: 50 Hz must be below the Nyquist"):
        lowpass(d, 50.0)
    with pytest.raises(ValueError, match=r"cutoff_hz: expected a finite number in \(0, inf\)"):
        lowpass(d, 0.0)
    with pytest.raises(ValueError, match="order"):
        lowpass(d, 10.0, order=0)
    rng = np.random.default_rng(0)
    tj = np.cumsum(rng.uniform(0.5, 1.5, 200)) / 100.0
    with pytest.raises(ValueError, match="uniformly sampled"):
        lowpass(_demo(tj, np.zeros((200, 6))), 10.0)
    with pytest.raises(ValueError, match="too few"):
        lowpass(_demo(t[:8], np.zeros((8, 6))), 10.0, order=4)
    with pytest.raises(ValueError, match="needs a wrench"):
        lowpass(Demonstration(t, np.zeros(200)), 10.0)


# ----------------------------------------------------------------------------- segmentation


def test_segment_contact_finds_onset_of_step():
    dt = 0.002
    t = 1.0 + np.arange(1000) * dt
    onset = 437
    force = np.zeros((1000, 6))
    force[onset:, 2] = -8.0  # contact: 8 N along -z
    force[:, 3] = 5.0  # a large moment must not count (default channels are the forces)
    rng = np.random.default_rng(1)
    force[:, :3] += rng.normal(scale=0.2, size=(1000, 3))
    d = _demo(t, force, params={"depth": 0.1})
    s = segment_contact(d, threshold=3.0)
    assert s.n_samples == 1000 - onset
    assert s.t[0] == 0.0
    np.testing.assert_allclose(s.t, t[onset:] - t[onset], atol=1e-15)
    np.testing.assert_array_equal(s.wrench, d.wrench[onset:])
    np.testing.assert_array_equal(s.motion, d.motion[onset:])
    rec = s.metadata["preprocessing"][-1]
    assert rec["onset_t"] == pytest.approx(t[onset]) and rec["channels"] == ["Fx", "Fy", "Fz"]
    assert s.progress[0] == 0.0 and s.progress[-1] == 1.0
    # keep 10 ms of the approach
    s2 = segment_contact(d, 3.0, keep_before_s=0.010)
    assert s2.n_samples == 1000 - onset + 5
    # by channel name
    s3 = segment_contact(d, 3.0, channels=["Fz"])
    assert s3.n_samples == s.n_samples
    # a sensor offset larger than the threshold: found again once the baseline is removed
    offset = d.replace(wrench=d.wrench + np.array([0.0, 4.0, 0.0, 0.0, 0.0, 0.0]))
    assert segment_contact(offset, 3.0).n_samples == 1000  # the offset alone "exceeds" it
    s4 = segment_contact(offset, 3.0, baseline_s=0.5)
    assert s4.n_samples == 1000 - onset
    np.testing.assert_array_equal(s4.wrench, offset.wrench[onset:])  # wrench not changed


def test_segment_contact_errors():
    t = np.linspace(0, 1, 100)
    w = np.zeros((100, 6))
    w[:, 0] = np.linspace(0, 2, 100)
    d = _demo(t, w)
    with pytest.raises(ValueError, match=r"threshold: .* never exceeds 5 \(largest value 2\)"):
        segment_contact(d, 5.0)
    w2 = w.copy()
    w2[-1, 0] = 10.0
    with pytest.raises(ValueError, match="fewer than 2 samples"):
        segment_contact(_demo(t, w2), 5.0)
    with pytest.raises(ValueError, match=r"threshold: expected a finite number in \(0, inf\)"):
        segment_contact(d, -1.0)
    with pytest.raises(ValueError, match="channels: no channel 'Fq'"):
        segment_contact(d, 1.0, channels=["Fq"])
    with pytest.raises(ValueError, match="channels: channel index 9"):
        segment_contact(d, 1.0, channels=[9])
    with pytest.raises(ValueError, match="keep_before_s"):
        segment_contact(d, 1.0, keep_before_s=-0.1)
    with pytest.raises(ValueError, match="baseline_s"):
        segment_contact(d, 1.0, baseline_s=np.inf)


# ----------------------------------------------------------------------------- moving average


def test_moving_average_known_answers():
    dt = 1e-3
    t = np.arange(2000) * dt
    # 30 ms at 1 kHz: 31 samples; a linear signal is unchanged away from the ends
    lin = 3.0 * t - 1.0
    out = moving_average(lin, 0.030, dt=dt)
    np.testing.assert_allclose(out[15:-15], lin[15:-15], atol=1e-12)
    # at the first sample the window holds samples 0..15: mean is lin at sample 7.5
    assert out[0] == pytest.approx(3.0 * 7.5 * dt - 1.0)
    # a sine is attenuated by the discrete boxcar gain sin(pi f N dt) / (N sin(pi f dt))
    f, N = 40.0, 31
    x = np.sin(2 * np.pi * f * t)
    gain = np.sin(np.pi * f * N * dt) / (N * np.sin(np.pi * f * dt))
    y = moving_average(np.column_stack([x, 2 * x]), 0.030, t=t)
    np.testing.assert_allclose(y[15:-15, 0], gain * x[15:-15], atol=1e-12)
    np.testing.assert_allclose(y[15:-15, 1], 2 * gain * x[15:-15], atol=1e-12)
    # equals a direct computation on a non-uniform grid
    rng = np.random.default_rng(2)
    tn = np.cumsum(rng.uniform(0.5e-3, 2e-3, 300))
    z = rng.normal(size=300)
    direct = np.array([z[np.abs(tn - ti) <= 0.015].mean() for ti in tn])
    np.testing.assert_allclose(moving_average(z, 0.030, t=tn), direct, atol=1e-12)
    # the uniform-grid fast path and the general path agree, windows of every size
    from asm.preprocessing._filters import _moving_average_search

    zz = rng.normal(size=(500, 3))
    for window in (0.0005, 0.001, 0.002, 0.0299, 0.030, 0.0301, 0.6, 2.0):
        np.testing.assert_allclose(
            moving_average(zz, window, t=t[:500]),
            _moving_average_search(zz, t[:500], window),
            atol=1e-12,
        )


def test_moving_average_on_recordings_and_bad_input():
    t = np.arange(100) * 1e-3
    w = np.random.default_rng(0).normal(size=(100, 6))
    d = _demo(t, w)
    m = moving_average(d)
    np.testing.assert_allclose(m.wrench, moving_average(w, 0.030, t=t))
    np.testing.assert_array_equal(d.wrench, w)  # not modified in place
    wf = np.asfortranarray(w)
    before = wf.copy()
    np.testing.assert_allclose(moving_average(wf, 0.030, dt=1e-3), m.wrench, atol=1e-12)
    np.testing.assert_array_equal(wf, before)  # any memory layout: input untouched
    with pytest.raises(ValueError, match="t, dt: give exactly one"):
        moving_average(w)
    with pytest.raises(ValueError, match="t, dt: only for arrays"):
        moving_average(d, dt=0.001)
    with pytest.raises(ValueError, match="window_s"):
        moving_average(w, 0.0, dt=0.001)
    with pytest.raises(ValueError, match="x: expected finite"):
        moving_average(np.array([1.0, np.nan]), dt=0.001)
    with pytest.raises(ValueError, match="t: expected shape"):
        moving_average(w, t=t[:-1])


# ----------------------------------------------------------------------------- reference


def test_subtract_reference_recovers_contact_force():
    """Self-motion disturbance + a known contact force; the free run removes the former."""
    fs = 1000.0
    rng = np.random.default_rng(4)

    def self_motion(s):  # depends on the trajectory only: a function of progress
        return np.column_stack([1.5 * np.sin(2 * np.pi * s), 0.8 * np.cos(np.pi * s)] * 3)

    def contact(s):  # smooth push profile, zero before s = 0.3
        f = np.where(s > 0.3, 10.0 * (1 - np.cos(np.pi * (s - 0.3) / 0.7)) / 2, 0.0)
        return np.column_stack([f, 0.5 * f, 0 * f, 0.1 * f, 0 * f, -0.2 * f])

    # the free-motion run is slower (3 s) than the push (2 s): aligned on progress
    t_ref = np.arange(3001) / fs
    s_ref = t_ref / t_ref[-1]
    ref = _demo(t_ref, self_motion(s_ref) + rng.normal(scale=0.05, size=(3001, 6)))
    t = np.arange(2001) / fs
    s = t / t[-1]
    noisy = self_motion(s) + contact(s) + rng.normal(scale=0.05, size=(2001, 6))
    d = _demo(t, noisy, params={"x": 0.45})
    out = subtract_reference(d, ref)
    err = out.wrench - contact(s)
    inner = slice(30, -30)
    # a 30 ms average shrinks noise 0.05 -> 0.05/sqrt(31) per run; both runs add up
    assert np.sqrt(np.mean(err[inner] ** 2)) < 0.025
    assert np.max(np.abs(err[inner])) < 0.1
    # without compensation the error is the self-motion (up to 1.5 N)
    assert np.max(np.abs(d.wrench - contact(s))) > 1.4
    assert out.params == {"x": 0.45}
    np.testing.assert_array_equal(out.motion, d.motion)
    # noiseless: exact up to the smoothing of the known functions
    ref0 = _demo(t_ref, self_motion(s_ref))
    d0 = _demo(t, self_motion(s) + contact(s))
    exact = moving_average(contact(s), 0.030, t=t) + (
        moving_average(self_motion(s), 0.030, t=t)
        - np.column_stack(
            [np.interp(s, s_ref, c) for c in moving_average(self_motion(s_ref), 0.030, t=t_ref).T]
        )
    )
    np.testing.assert_allclose(subtract_reference(d0, ref0).wrench, exact, atol=1e-12)


def test_subtract_reference_time_alignment_and_errors():
    t = np.arange(1001) / 1000.0
    base = np.column_stack([np.sin(3 * t)] * 6)
    ref = _demo(t, base)
    d = _demo(t[:600], base[:600] + 2.0)
    out = subtract_reference(d, ref, align="time")
    np.testing.assert_allclose(out.wrench[20:-20], 2.0, atol=1e-12)
    with pytest.raises(ValueError, match="reference: lasts"):
        subtract_reference(ref, d, align="time")
    with pytest.raises(ValueError, match="align"):
        subtract_reference(d, ref, align="phase")
    with pytest.raises(ValueError, match="reference: channels"):
        subtract_reference(d, drop_channels(ref, ["Fz"]))
    with pytest.raises(ValueError, match="reference: expected a Demonstration"):
        subtract_reference(d, base)


# ----------------------------------------------------------------------------- channels


def test_drop_and_select_channels():
    t = np.linspace(0, 1, 5)
    w = np.arange(30.0).reshape(5, 6)
    d = _demo(t, w)
    dd = drop_channels(d, ["Fz", "Tx", "Ty"])  # Girgin and Ugur; Tx/Ty name Mx/My
    assert dd.channel_names == ("Fx", "Fy", "Mz")
    np.testing.assert_array_equal(dd.wrench, w[:, [0, 1, 5]])
    assert dd.metadata["preprocessing"][-1] == {
        "op": "drop_channels",
        "dropped": ["Fz", "Mx", "My"],
    }
    sel = select_channels(d, ["Mz", "Fx"])
    assert sel.channel_names == ("Mz", "Fx")
    np.testing.assert_array_equal(sel.wrench, w[:, [5, 0]])
    np.testing.assert_array_equal(select_channels(d, 2).wrench, w[:, [2]])
    assert d.channel_names == ("Fx", "Fy", "Fz", "Mx", "My", "Mz")  # untouched
    with pytest.raises(ValueError, match="no channel 'Fw'"):
        drop_channels(d, ["Fw"])
    with pytest.raises(ValueError, match="named twice"):
        select_channels(d, ["Fx", 0])
    with pytest.raises(ValueError, match="every channel"):
        drop_channels(d, range(6))
    with pytest.raises(ValueError, match="at least one"):
        select_channels(d, [])
    lib = DemonstrationLibrary([d, d])
    assert drop_channels(lib, "Fz").channel_names == ("Fx", "Fy", "Mx", "My", "Mz")


def test_girgin_ugur_pipeline_gives_a_valid_table():
    """Three pushes at one position + a free run: compensate, drop Fz/Tx/Ty, tabulate."""
    from asm.table import check_table, recording_bounds

    rng = np.random.default_rng(7)
    t = np.arange(1500) / 500.0  # 3 s at 500 Hz
    s = t / t[-1]
    joints = np.column_stack([np.sin(s + k) for k in range(7)])  # a 7-joint arm

    def self_motion():
        return np.column_stack([np.cos(2 * np.pi * s)] * 6) + rng.normal(0, 0.05, (1500, 6))

    push = np.column_stack([5 * s, 2 * s, 0 * s, 0 * s, 0 * s, 0.3 * s])
    ref = Demonstration(t, joints, self_motion(), metadata={"run": "free"})
    runs = [
        Demonstration(t, joints, self_motion() + push, params={"wrist": 0.7}, metadata={"run": i})
        for i in range(3)
    ]
    lib = drop_channels(subtract_reference(DemonstrationLibrary(runs), ref), ["Fz", "Tx", "Ty"])
    assert lib.channel_names == ("Fx", "Fy", "Mz")
    X, y, groups = lib.to_table()
    check_table(X, y)
    assert recording_bounds(X) == [(0, 1500), (1500, 3000), (3000, 4500)]
    np.testing.assert_array_equal(groups, 0.7)
    inner = np.r_[20:1480]
    for a in (0, 1500, 3000):
        err = y[a + inner] - push[inner][:, [0, 1, 5]]
        assert np.sqrt(np.mean(err**2)) < 0.03
    ops = [step["op"] for step in lib[0].metadata["preprocessing"]]
    assert ops == ["subtract_reference", "drop_channels"]
    assert lib[2].metadata["run"] == 2
