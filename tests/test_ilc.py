"""Known-answer tests of the learned feed-forward (iterative learning over the phase)."""

import itertools

import numpy as np
import pytest

from asm.admittance import AdmittanceAdapter
from asm.ilc import IterativeOffsetLearner
from asm.persistence import load, save

S = np.linspace(0.0, 1.0, 400)


def test_basis_is_a_partition_of_unity_and_constants_are_exact():
    ilc = IterativeOffsetLearner(n_basis=12, n_dims=2, ridge=0.0)
    np.testing.assert_allclose(ilc.basis(S).sum(axis=1), 1.0)
    W = ilc.encode(S, np.tile([0.003, -0.2], (S.size, 1)))
    ilc.weights_ = W
    np.testing.assert_allclose(ilc(S), np.tile([0.003, -0.2], (S.size, 1)), atol=1e-8)


def test_encode_recovers_weights_in_the_span():
    rng = np.random.default_rng(0)
    ilc = IterativeOffsetLearner(n_basis=15, n_dims=3, ridge=0.0)
    W = rng.normal(size=(15, 3))
    np.testing.assert_allclose(ilc.encode(S, ilc.basis(S) @ W), W, atol=1e-8)


@pytest.mark.parametrize(
    ("gain", "c", "forgetting"), [(1.0, 0.5, 0.0), (0.6, 0.8, 0.0), (0.8, 0.5, 0.1)]
)
def test_geometric_convergence_on_a_repeated_linear_plant(gain, c, forgetting):
    """Residual a_k = c (d - ff_k): W_k - W* = (1 - lambda - gamma c)^k (W_0 - W*)."""
    ilc = IterativeOffsetLearner(n_basis=20, n_dims=1, gain=gain, forgetting=forgetting, ridge=0.0)
    rng = np.random.default_rng(1)
    W_d = rng.normal(scale=1e-3, size=(20, 1))
    d = ilc.basis(S) @ W_d  # the offset the task needs, inside the span
    W_star = gain * c * W_d / (forgetting + gain * c)
    rate = 1.0 - forgetting - gain * c
    err0 = np.linalg.norm(ilc.weights_ - W_star)
    for k in range(1, 8):
        residual = c * (d - ilc(S))
        ilc.update(S, residual)
        np.testing.assert_allclose(
            np.linalg.norm(ilc.weights_ - W_star), abs(rate) ** k * err0, rtol=1e-6
        )
    assert ilc.n_updates_ == 7
    rms = [h["rms_residual"] for h in ilc.history_]
    if forgetting == 0.0:
        np.testing.assert_allclose(np.array(rms[1:]) / np.array(rms[:-1]), abs(rate), rtol=1e-6)


def _spring_wall_execution(ilc, dt=1e-3, duration=1.0):
    """1-D tool along a DMP-like ramp into a spring wall, tracking a phase-varying force.

    Returns the RMS force error and the residual adapter offsets over the phase.
    """
    k_wall = 5000.0
    ad = AdmittanceAdapter(stiffness=1000.0, damping=100.0, wrench_on="tool")
    n = int(duration / dt)
    s = np.arange(n) / (n - 1)
    x_dmp = 0.004 * s  # planned: 4 mm into the wall at the end
    f_des = 8.0 * np.sin(np.pi * s) + 4.0 * s  # expected contact force (N)
    dp = np.zeros(3)
    err, res = [], []
    for i in range(n):
        ff = ilc(s[i])[0]
        x = x_dmp[i] + ff + dp[0]
        f_mes = -k_wall * max(x, 0.0)
        e = -f_des[i] - f_mes
        err.append(e)
        dp, _ = ad.step(dt, np.array([e, 0.0, 0.0]), np.zeros(3))
        res.append(dp[0])
    return float(np.sqrt(np.mean(np.square(err)))), s, np.array(res)[:, None]


def test_learning_against_a_spring_wall_shrinks_the_force_error():
    ilc = IterativeOffsetLearner(n_basis=25, n_dims=1, gain=1.0)
    errors = []
    for _ in range(5):
        rmse, s, res = _spring_wall_execution(ilc)
        errors.append(rmse)
        ilc.update(s, res)
    assert all(b < a for a, b in itertools.pairwise(errors)), errors
    assert errors[-1] < 0.2 * errors[0], errors


def test_forgetting_shrinks_weights_without_new_residual():
    ilc = IterativeOffsetLearner(n_basis=10, n_dims=1, forgetting=0.25)
    ilc.weights_ = np.ones((10, 1))
    ilc.update(S, np.zeros((S.size, 1)))
    np.testing.assert_allclose(ilc.weights_, 0.75)


def test_persistence_round_trip(tmp_path):
    ilc = IterativeOffsetLearner(n_basis=8, n_dims=6, gain=0.5)
    ilc.update(S, np.outer(S, np.arange(6)))
    save(ilc, tmp_path / "ilc.npz")
    back = load(tmp_path / "ilc.npz")
    np.testing.assert_allclose(back(S), ilc(S))
    assert back.n_updates_ == 1 and back.gain == 0.5


# The rejected constructor arguments: tests/test_faults_control_loop.py
# (test_learner_rejects_bad_parameters).


def test_bad_update_input():
    ilc = IterativeOffsetLearner(n_dims=2)
    with pytest.raises(ValueError, match="offsets"):
        ilc.update(S, np.zeros((S.size, 3)))
    with pytest.raises(ValueError, match="s:"):
        ilc.update(S * 2, np.zeros((S.size, 2)))
    with pytest.raises(ValueError, match="offsets"):
        ilc.update(S, np.full((S.size, 2), np.nan))
