"""The coupling term zeta = K1 J^T K2 (F - F_des) (Girgin and Ugur, §II-B, eq. 5)."""

import numpy as np
import pytest

from asm.coupling import ForceCoupling


def test_matches_the_closed_form_with_matrix_gains():
    rng = np.random.default_rng(0)
    J = rng.normal(size=(6, 7))
    F, F_des = rng.normal(size=6), rng.normal(size=6)
    K1 = np.diag(rng.uniform(1, 20, size=7))
    A = rng.normal(size=(6, 6))
    K2 = A @ A.T + np.eye(6)
    zeta = ForceCoupling(K1, K2)(J, F, F_des)
    assert np.allclose(zeta, K1 @ J.T @ K2 @ (F - F_des), rtol=0, atol=1e-12)


def test_paper_defaults_are_10_and_identity():
    J = np.arange(42.0).reshape(6, 7) / 10
    F = np.array([1.0, -2.0, 0.5, 0.0, 0.1, 0.2])
    assert np.allclose(ForceCoupling()(J, F, np.zeros(6)), 10 * J.T @ F)


def test_channel_selection_drops_rows():
    rng = np.random.default_rng(1)
    J = rng.normal(size=(6, 7))
    F = rng.normal(size=6)
    keep = (0, 1, 5)  # Girgin and Ugur (§III-C) drop Fz, Mx, My
    c = ForceCoupling(channels=keep)
    expected = 10 * J[list(keep)].T @ F[list(keep)]
    assert np.allclose(c(J, F, np.zeros(6)), expected)
    assert np.allclose(c(J, F, np.zeros(3)), expected)  # reduced F_des from a 3-channel model


def test_yields_to_an_unexpected_force():
    # a planar point "arm" with identity Jacobian: an unexpected +x contact force moves +x
    zeta = ForceCoupling(K1=1.0)(np.eye(2), [3.0, 0.0], [0.0, 0.0])
    assert zeta[0] > 0 and zeta[1] == 0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"K1": -1.0}, "K1"),
        ({"K1": [1.0, np.nan]}, "K1"),
        ({"K2": [[1.0, 0.0], [0.0, -2.0]]}, "K2"),
        ({"K2": np.eye(2), "channels": (0, 1, 2)}, "K2: expected size 3"),
    ],
)
def test_bad_gains_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ForceCoupling(**kwargs)


def test_shape_mismatch_raises():
    with pytest.raises(ValueError, match="F, F_des"):
        ForceCoupling()(np.eye(6)[:, :3], np.zeros(5), np.zeros(5))
    with pytest.raises(ValueError, match="J: expected a 2-D"):
        ForceCoupling()(np.zeros(6), np.zeros(6), np.zeros(6))


def test_damped_pinv_mode_moves_the_sensor_along_the_error_only():
    rng = np.random.default_rng(5)
    J = rng.normal(size=(6, 7))
    F = rng.normal(size=6)
    keep = (0, 1, 5)
    lam = 1e-9
    c = ForceCoupling(K1=2.0, channels=keep, mapping="damped_pinv", damping=lam)
    z = c(J, F, np.zeros(6))
    E = np.zeros(6)
    E[list(keep)] = F[list(keep)]
    # closed form, and J zeta = K1 E: no motion along the dropped rows (vz, wx, wy)
    assert np.allclose(z, 2.0 * J.T @ np.linalg.solve(J @ J.T + lam * np.eye(6), E), atol=1e-10)
    assert np.allclose(J @ z, 2.0 * E, atol=1e-6)
    # the paper's J^T mapping does move along the dropped rows
    zt = ForceCoupling(K1=2.0, channels=keep)(J, F, np.zeros(6))
    assert np.abs((J @ zt)[[2, 3, 4]]).max() > 0.1
    # the default stays eq. 5
    assert ForceCoupling().mapping == "transpose"
    with pytest.raises(ValueError, match="mapping"):
        ForceCoupling(mapping="inverse")
    with pytest.raises(ValueError, match="damping"):
        ForceCoupling(mapping="damped_pinv", damping=0.0)


def _layouts(J):
    """``J`` C-ordered, Fortran-ordered, a transposed view and a strided (non-contiguous) view."""
    wide = np.repeat(J, 2, axis=1)
    return [J, np.asfortranarray(J), np.ascontiguousarray(J.T).T, wide[:, ::2]]


@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"K1": 3.5, "K2": 0.7, "channels": (0, 1, 5)},
        {"K1": np.linspace(1.0, 2.0, 7), "K2": np.array([1.0, 0.5, 2.0]), "channels": (5, 0, 1)},
        {"K1": 2.0, "K2": np.linspace(0.5, 1.5, 6)},
    ],
    ids=["scalar", "scalar-channels", "diagonal-channels", "diagonal-K2"],
)
def test_the_fast_path_equals_the_matmul_expression_to_the_bit(kw):
    # the call uses ndarray.dot / take for speed; known answer: the expression of eq. 5 with @
    # and fancy indexing (the former implementation), bit for bit, on every memory layout
    rng = np.random.default_rng(4)
    c = ForceCoupling(**kw)
    ch, K1 = c.channels, c.K1
    for J in _layouts(rng.normal(size=(6, 7)) * 3.0):
        F, F_des = rng.normal(size=6) * 10.0, rng.normal(size=6)
        Js = J if ch is None else J[ch]
        e = F - F_des if ch is None else F[ch] - F_des[ch]
        if isinstance(c.K1, float) and isinstance(c.K2, float):
            want = (c.K1 * c.K2 * e) @ Js
        else:
            w = c.K2 * e if isinstance(c.K2, float) else c.K2 @ e
            want = K1 * (w @ Js) if isinstance(K1, float) else K1 @ (w @ Js)
        got = c(J, F, F_des)
        assert np.array_equal(got, want) and got.dtype == np.float64
        np.testing.assert_allclose(got, c._general(Js, J, e, None, False), rtol=1e-15)


def test_other_input_dtypes_keep_their_former_result_dtype():
    J = np.random.default_rng(5).normal(size=(6, 7))
    F = np.linspace(-1.0, 1.0, 6).astype(np.float32)
    c = ForceCoupling(K1=2.0, K2=0.5)
    got = c(J, F, np.zeros(6, dtype=np.float32))
    assert np.array_equal(got, (1.0 * F) @ J)  # K1 K2 = 1, a float32 error as before
    np.testing.assert_array_equal(c(J.tolist(), F.tolist(), [0.0] * 6), (1.0 * F.astype(float)) @ J)


def test_a_non_finite_input_is_named_on_the_fast_path():
    J = np.ones((6, 7))
    c = ForceCoupling(K1=1.0, K2=1.0, channels=(0, 1, 5))
    F = np.ones(6)
    F[1] = np.nan
    with pytest.raises(ValueError, match="F: expected finite values"):
        c(J, F, np.zeros(6))
    J[5, 3] = np.inf
    with pytest.raises(ValueError, match="J: expected finite values"):
        c(J, np.ones(6), np.zeros(6))
    J = np.ones((6, 7))
    J[2, 0] = np.nan  # a dropped row: not used, so not an error
    assert np.array_equal(c(J, np.ones(6), np.zeros(6)), np.full(7, 3.0))
    with np.errstate(over="ignore"), pytest.raises(ValueError, match="overflowed"):
        ForceCoupling(K1=1e6, K2=1e6)(np.full((6, 7), 1e300), np.ones(6), np.zeros(6))
