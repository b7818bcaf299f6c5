"""The force coupling term of associative skill memories (Girgin and Ugur, eqs. 5-6).

``zeta = K1 J^T K2 (F - F_des)`` maps the wrench error at the sensor into the joint space of a
DMP, where it is added to the right-hand side of the transformation system
``tau * dz/dt = alpha_z (beta_z (g - y) - z) + f(x) + zeta`` (Girgin and Ugur, §II-B, eq. 6).

Sign convention: ``F`` is the wrench the environment exerts on the end effector (what a wrist
force/torque sensor measures once the weight of the tool is removed), expressed in the frame
of the rows of ``J``. With positive-definite gains the term therefore yields to an unexpected
contact force and pushes towards an expected one that is missing.

``mapping="damped_pinv"`` is an optional departure from eq. 5, not in the paper: the wrench
error is mapped by ``J^T (J J^T + lambda I)^-1`` (the damped pseudo-inverse, the full ``J``
with zero error on the dropped channels) instead of ``J^T``. Its static joint offset
``dq ~ zeta / (alpha_z beta_z)`` then moves the sensor frame along the error itself,
``J dq ~ K1 e / (alpha_z beta_z)``, and not along ``J J^T e``: on a redundant 7-DoF arm
a table-plane force error no longer turns into vertical motion or tilt. ``J^T`` stays the
default.

Variance-aware gains (not in either paper; off by default). Sensory models of the GMR family
predict a covariance with the mean, and an LWR model's spread can be estimated from its
library (:func:`asm.skill.wrench_std`). Two options let the correction trust the model
where it is sure (both act on the wrench error ``e`` of the selected channels before
``K2``; :func:`variance_shaped_error` is the shared rule, also used by
:class:`asm.admittance.AdmittanceAdapter`):

- ``variance_scaling="inverse"``: each channel's error is multiplied by
  ``g_c = 1 / (1 + sigma_c / sigma_ref_c)``, so with scalar gains the effective gain of
  channel ``c`` is ``K1 K2 / (1 + sigma_c / sigma_ref_c)``: the full gain where the model is
  certain (``sigma -> 0``), half of it at ``sigma = sigma_ref``, vanishing where it is not;
- ``deadband_k=k``: no correction while the error lies within ``k`` standard deviations.
  With per-channel standard deviations ``sigma`` (shape ``(m,)``) each channel is
  soft-thresholded, ``e_c -> sign(e_c) max(|e_c| - k sigma_c, 0)`` (zero inside, linear with
  unit slope outside, continuous); with a covariance ``Sigma`` (shape ``(m, m)``) the
  Mahalanobis distance ``d = sqrt(e^T Sigma^-1 e)`` is used, ``e -> e max(1 - k / d, 0)``
  (zero inside the ``k``-sigma ellipsoid, the radial excess outside).

The dead-band is applied first, then the scaling. The standard deviation or covariance is
passed per call (``coupling(J, F, F_des, sigma=...)``), the model's prediction at the
current progress.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm._checks import check_scalar
from asm.quaternion import _is_complex

__all__ = ["GAIN_MAX", "VARIANCE_SCALINGS", "ForceCoupling", "variance_shaped_error"]

#: Largest accepted magnitude of a gain entry (K1, K2) and of ``damping``.
GAIN_MAX = 1e6

#: Accepted values of ``variance_scaling`` (None: constant gains).
VARIANCE_SCALINGS = (None, "inverse")

_F64 = np.dtype(np.float64)


def _real(value: ArrayLike, name: str, what: str) -> NDArray[np.float64]:
    """Return ``value`` as a float64 array, or raise ValueError naming ``name``.

    Strings, ``None``, complex numbers and integers beyond the float range are refused.
    """
    if _is_complex(value) or isinstance(value, str | bytes):
        raise ValueError(f"{name}: expected {what}, got {value!r}")
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"{name}: expected {what}, got {value!r}") from exc


def _gain(value: ArrayLike, n: int | None, name: str) -> NDArray[np.float64] | float:
    if isinstance(value, bool):
        raise ValueError(f"{name}: expected a numeric gain, got {value!r}")
    a = _real(value, name, "a numeric gain")
    if not np.all(np.isfinite(a)) or np.any(np.abs(a) > GAIN_MAX):
        raise ValueError(
            f"{name}: expected finite gains of magnitude <= {GAIN_MAX:g}, got {value!r}"
        )
    if a.ndim == 0:
        if a < 0:
            raise ValueError(f"{name}: expected a non-negative gain, got {float(a)}")
        return float(a)
    if a.ndim == 1:
        if np.any(a < 0):
            raise ValueError(f"{name}: expected non-negative diagonal gains, got {a}")
        a = np.diag(a)
    if a.ndim != 2 or a.shape[0] != a.shape[1]:
        raise ValueError(f"{name}: expected a scalar, a diagonal (n,) or a square (n, n) matrix")
    if n is not None and a.shape[0] != n:
        raise ValueError(
            f"{name}: expected size {n} (a scalar, {n} diagonal gains or an ({n}, {n}) matrix "
            f"for the {n} selected channels), got {a.shape[0]}"
        )
    sym = 0.5 * (a + a.T)
    if np.linalg.eigvalsh(sym).min() < -1e-12:
        raise ValueError(f"{name}: expected a positive semi-definite gain matrix")
    return a


def _channels(channels: ArrayLike | None) -> NDArray[np.intp] | None:
    if channels is None:
        return None
    a = np.asarray(channels)
    what = "channels: expected a non-empty 1-D sequence of distinct non-negative integer indices"
    if a.ndim != 1 or a.size == 0 or a.dtype == bool or not np.issubdtype(a.dtype, np.integer):
        raise ValueError(f"{what}, got {channels!r}")
    if np.any(a < 0) or np.unique(a).size != a.size:
        raise ValueError(f"{what}, got {channels!r}")
    return a.astype(np.intp)


def check_variance_options(
    variance_scaling: str | None, sigma_ref: ArrayLike, deadband_k: float | None
) -> tuple[NDArray[np.float64] | float, float | None]:
    """Validate the variance-aware options; return ``sigma_ref`` and ``deadband_k`` checked.

    Parameters
    ----------
    variance_scaling : {None, "inverse"}
        See :func:`variance_shaped_error`.
    sigma_ref : float or array of shape (m,)
        Reference standard deviation(s) of the scaling, positive and finite (units of the
        wrench channels: N, N·m).
    deadband_k : float or None
        Width of the dead-band in standard deviations, in [0, 1e6].

    Returns
    -------
    sigma_ref : float or ndarray of shape (m,)
    deadband_k : float or None

    Raises
    ------
    ValueError
        Naming the argument that is out of range.
    """
    if not (variance_scaling is None or isinstance(variance_scaling, str)) or (
        variance_scaling not in VARIANCE_SCALINGS
    ):
        raise ValueError(
            f"variance_scaling: expected one of {VARIANCE_SCALINGS}, got {variance_scaling!r}"
        )
    ref = _real(sigma_ref, "sigma_ref", "positive numbers")
    if ref.ndim > 1 or ref.size == 0 or not np.all(np.isfinite(ref)) or np.any(ref <= 0):
        raise ValueError(
            f"sigma_ref: expected a positive finite scalar or 1-D array, got {sigma_ref!r}"
        )
    ref_out: NDArray[np.float64] | float = float(ref) if ref.ndim == 0 else ref
    if deadband_k is not None:
        deadband_k = check_scalar(deadband_k, "deadband_k", high=GAIN_MAX, low_open=False)
    return ref_out, deadband_k


def _sigma_array(sigma: ArrayLike, m: int) -> NDArray[np.float64]:
    what = f"sigma: expected standard deviations of shape ({m},) or a covariance ({m}, {m})"
    if sigma is None:
        raise ValueError(f"{what} with variance_scaling or deadband_k set, got None")
    a = _real(sigma, "sigma", f"standard deviations ({m},) or a covariance ({m}, {m})")
    if a.shape not in ((m,), (m, m)):
        raise ValueError(f"{what}, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError("sigma: expected finite values (found NaN or inf)")
    d = a if a.ndim == 1 else np.diagonal(a)
    if np.any(d < 0):
        raise ValueError(f"sigma: expected non-negative standard deviations (variances), got {d}")
    return a


def variance_shaped_error(
    e: ArrayLike,
    sigma: ArrayLike,
    *,
    variance_scaling: str | None = None,
    sigma_ref: ArrayLike = 1.0,
    deadband_k: float | None = None,
) -> NDArray[np.float64]:
    """Apply the dead-band and the variance scaling to a wrench error (see the module notes).

    Parameters
    ----------
    e : array of shape (m,)
        Wrench error (N, N·m).
    sigma : array of shape (m,) or (m, m)
        Predicted standard deviation of each channel (N, N·m), or the covariance
        (N², N·m², ...). With a covariance the dead-band is the Mahalanobis one and the
        scaling uses ``sqrt(diag(Sigma))``.
    variance_scaling : {None, "inverse"}, default=None
        ``"inverse"``: ``e_c -> e_c / (1 + sigma_c / sigma_ref_c)``.
    sigma_ref : float or array of shape (m,), default=1.0
        Reference standard deviation of the scaling (units of ``sigma``).
    deadband_k : float, optional
        Dead-band width in standard deviations: per channel ``sign(e) max(|e| - k sigma, 0)``,
        with a covariance ``e max(1 - k / d, 0)``, ``d`` the Mahalanobis distance.

    Returns
    -------
    ndarray of shape (m,)
        The shaped error (a new array).

    Raises
    ------
    ValueError
        If ``sigma`` is missing, of the wrong shape, not finite, has a negative
        (co)variance, or a covariance is singular for the Mahalanobis dead-band; if ``e`` is
        not a real 1-D array, or an option is out of range (as
        :func:`check_variance_options`).

    Examples
    --------
    >>> variance_shaped_error([3.0, -0.5], [1.0, 1.0], deadband_k=1.0).tolist()
    [2.0, -0.0]
    >>> variance_shaped_error([2.0], [1.0], variance_scaling="inverse", sigma_ref=1.0).tolist()
    [1.0]
    """
    sigma_ref, deadband_k = check_variance_options(variance_scaling, sigma_ref, deadband_k)
    return _variance_shaped_error(e, sigma, variance_scaling, sigma_ref, deadband_k)


def _variance_shaped_error(
    e: ArrayLike,
    sigma: ArrayLike,
    variance_scaling: str | None,
    sigma_ref: NDArray[np.float64] | float,
    deadband_k: float | None,
) -> NDArray[np.float64]:
    """Shape the error as :func:`variance_shaped_error`, its options checked already."""
    e = _real(e, "e", "a real 1-D error").copy()
    if e.ndim != 1:
        raise ValueError(f"e: expected a 1-D error, got shape {e.shape}")
    a = _sigma_array(sigma, e.shape[0])
    std = a if a.ndim == 1 else np.sqrt(np.diagonal(a))
    if deadband_k is not None:
        if a.ndim == 1:
            e = np.sign(e) * np.maximum(np.abs(e) - deadband_k * std, 0.0)
        elif np.any(e):
            try:
                d2 = float(e @ np.linalg.solve(a, e))
            except np.linalg.LinAlgError as exc:
                raise ValueError(
                    "sigma: the covariance is singular (the Mahalanobis dead-band needs a "
                    "positive-definite covariance)"
                ) from exc
            d = math.sqrt(max(d2, 0.0))
            e = e * (max(1.0 - deadband_k / d, 0.0) if d > 0 else 0.0)
    if variance_scaling == "inverse":
        ref = np.asarray(sigma_ref, dtype=np.float64)
        if ref.ndim == 1 and ref.shape != e.shape:
            raise ValueError(f"sigma_ref: expected {e.shape[0]} values, got {ref.shape[0]}")
        e = e / (1.0 + std / ref)
    return e


class ForceCoupling:
    """Joint-space coupling term ``zeta = K1 J^T K2 (F - F_des)``.

    Parameters
    ----------
    K1 : float, array of shape (n_joints,) or (n_joints, n_joints), default=10.0
        Joint-space gain (Girgin and Ugur use ``10 I``). A scalar means ``K1 * I``.
    K2 : float, array of shape (m,) or (m, m), default=1.0
        Task-space gain on the wrench error (Girgin and Ugur use ``I``). ``m`` is the number of
        selected wrench channels.
    channels : sequence of int, optional
        Rows of the wrench (and of ``J``) used, e.g. ``(0, 1, 5)`` to drop Fz, Mx and My as in
        Girgin and Ugur, §III-C. Default: all rows of ``J``.
    mapping : {"transpose", "damped_pinv"}, default="transpose"
        ``"transpose"``: Girgin and Ugur, eq. 5, ``zeta = K1 J^T K2 e``. ``"damped_pinv"`` (not in
        the paper, see the module notes): ``zeta = K1 J^T (J J^T + damping I)^-1 E``, ``J``
        all rows, ``E`` the error ``K2 e`` on the selected rows and 0 on the dropped ones.
    damping : float, default=1e-3
        ``lambda`` of ``"damped_pinv"`` (units of ``J J^T``: m² for translational rows);
        keeps the mapping bounded near singularities; in (0, 1e6].
    variance_scaling : {None, "inverse"}, default=None
        ``"inverse"`` (not in the paper, see the module notes): the gain of channel ``c``
        becomes ``K / (1 + sigma_c / sigma_ref_c)``, ``sigma`` passed per call. ``None``:
        constant gains (eq. 5).
    sigma_ref : float or array of shape (m,), default=1.0
        Reference standard deviation of the scaling (N, N·m; the selected channels).
    deadband_k : float, optional
        Dead-band of ``deadband_k`` standard deviations (Mahalanobis with a covariance):
        no correction while the error is within it, the excess outside (module notes).
        ``None``: no dead-band.

    Raises
    ------
    ValueError
        On construction, for gains that are not finite, negative (or not positive
        semi-definite) or larger than ``GAIN_MAX`` (1e6) in magnitude, a ``K2`` whose size
        does not match ``channels``, channel indices that are not distinct non-negative
        integers, or a ``damping`` outside (0, 1e6]. On a call, for shapes that do not fit,
        a channel index beyond the rows of ``J`` or a non-finite ``J``, ``F`` or ``F_des``
        (the message names the argument).

    Notes
    -----
    The call is the control-loop fast path: its finiteness check is one sum over the result.

    References
    ----------
    Girgin and Ugur, §II-B, eqs. 5-6.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.coupling import GAIN_MAX, VARIANCE_SCALINGS, ForceCoupling
    >>> coupling = ForceCoupling(K1=2.0, K2=1.0, channels=[0, 1, 2])
    >>> J = np.eye(6)[:, :3]  # a 3-joint arm whose joints move the tool along x, y, z
    >>> zeta = coupling(J, F=[1.0, 0.0, -5.0, 0, 0, 0], F_des=[0.0, 0.0, -4.0, 0, 0, 0])
    >>> print(np.round(zeta, 3))
    [ 2.  0. -2.]
    >>> print(GAIN_MAX, VARIANCE_SCALINGS)
    1000000.0 (None, 'inverse')
    """

    def __init__(
        self,
        K1: ArrayLike = 10.0,
        K2: ArrayLike = 1.0,
        channels: ArrayLike | None = None,
        mapping: str = "transpose",
        damping: float = 1e-3,
        variance_scaling: str | None = None,
        sigma_ref: ArrayLike = 1.0,
        deadband_k: float | None = None,
    ) -> None:
        if not isinstance(mapping, str) or mapping not in ("transpose", "damped_pinv"):
            raise ValueError(f"mapping: expected 'transpose' or 'damped_pinv', got {mapping!r}")
        damping = check_scalar(damping, "damping", high=GAIN_MAX)
        K1 = _gain(K1, None, "K1")
        ch = _channels(channels)
        K2 = _gain(K2, None if ch is None else ch.size, "K2")
        sigma_ref, deadband_k = check_variance_options(variance_scaling, sigma_ref, deadband_k)
        if isinstance(sigma_ref, np.ndarray) and ch is not None and sigma_ref.size != ch.size:
            raise ValueError(
                f"sigma_ref: expected {ch.size} values (the selected channels), got "
                f"{sigma_ref.size}"
            )
        self.mapping = mapping
        self.damping = damping
        self.K1 = K1
        self.channels = ch
        self.K2 = K2
        self.variance_scaling = variance_scaling
        self.sigma_ref = sigma_ref
        self.deadband_k = deadband_k
        self._shaped = variance_scaling is not None or deadband_k is not None
        self._ch_max = -1 if ch is None else int(ch.max())
        self._pinv = mapping == "damped_pinv"
        both_scalar = isinstance(self.K1, float) and isinstance(self.K2, float)
        self._scalar_gain = self.K1 * self.K2 if both_scalar else None
        self._fast = self._scalar_gain is not None and not self._shaped and not self._pinv
        self._gain0d = None if self._scalar_gain is None else np.array(self._scalar_gain)
        self._gains_contiguous = all(
            isinstance(K, float) or K.flags.c_contiguous or K.flags.f_contiguous
            for K in (self.K1, self.K2)
        )

    def _check_rows(self, n_rows: int) -> None:
        if self._ch_max >= n_rows:
            raise ValueError(
                f"channels: index {self._ch_max} is out of range for a wrench (and J) of "
                f"{n_rows} rows"
            )

    def error(self, F: ArrayLike, F_des: ArrayLike, n_rows: int) -> NDArray[np.float64]:
        """Return the wrench error ``F - F_des`` restricted to the selected channels.

        ``F`` and ``F_des`` may hold either all ``n_rows`` channels or only the selected ones.
        """
        if isinstance(n_rows, bool) or not isinstance(n_rows, int | np.integer) or n_rows < 1:
            raise ValueError(f"n_rows: expected a positive integer, got {n_rows!r}")
        F = _real(F, "F", "a real 1-D wrench")
        F_des = _real(F_des, "F_des", "a real 1-D wrench")
        if F.ndim != 1 or F_des.ndim != 1:
            raise ValueError(f"F, F_des: expected 1-D wrenches, got {F.shape} and {F_des.shape}")
        if self.channels is not None:
            self._check_rows(n_rows)
            if F.shape[0] == n_rows:
                F = F[self.channels]
            if F_des.shape[0] == n_rows:
                F_des = F_des[self.channels]
        return F - F_des

    def __call__(
        self, J: ArrayLike, F: ArrayLike, F_des: ArrayLike, sigma: ArrayLike | None = None
    ) -> NDArray[np.float64]:
        """Evaluate the coupling term.

        Parameters
        ----------
        J : array of shape (n_rows, n_joints)
            Jacobian of the sensor frame (rows: the wrench channels, e.g. 6 for
            ``(vx, vy, vz, wx, wy, wz)``; columns: joints).
        F : array of shape (n_rows,) or (m,)
            Measured wrench on the end effector (N, N·m).
        F_des : array of shape (n_rows,) or (m,)
            Expected wrench from the sensory model (N, N·m).
        sigma : array of shape (n_rows,), (m,), (n_rows, n_rows) or (m, m), optional
            The model's predicted standard deviation (N, N·m) or covariance at this
            progress, in the frame of ``F``; required with ``variance_scaling`` or
            ``deadband_k``, ignored without them.

        Returns
        -------
        ndarray of shape (n_joints,)
            ``zeta``, in the units of the DMP's ``tau * dz/dt`` (rad for a joint-space DMP
            whose ``z = tau * dq/dt``).

        Raises
        ------
        ValueError
            If ``J``, ``F``, ``F_des`` or ``sigma`` is not a real array of its shape, holds
            NaN or inf, or the term overflows (the message names the argument).
        """
        try:  # free unless it raises: a wrong type is named on the way out
            nd = np.ndarray
            J = J if type(J) is nd else np.asarray(J, dtype=np.float64)
            F = F if type(F) is nd else np.asarray(F, dtype=np.float64)
            F_des = F_des if type(F_des) is nd else np.asarray(F_des, dtype=np.float64)
            if J.ndim != 2:
                raise ValueError(
                    f"J: expected a 2-D Jacobian (n_rows, n_joints), got shape {J.shape}"
                )
            if F.ndim != 1 or F_des.ndim != 1:
                raise ValueError(
                    f"F, F_des: expected 1-D wrenches, got {F.shape} and {F_des.shape}"
                )
            # ndarray.dot and take make the same BLAS products and copies as @ and fancy indexing
            # (bit-identical results) with less overhead, for contiguous operands (a strided J
            # keeps @, whose loop for it differs from dot's)
            ch = self.channels
            J_full = J
            if ch is not None:
                n_rows = J.shape[0]
                if self._ch_max >= n_rows:
                    self._check_rows(n_rows)
                if F.shape[0] == n_rows:
                    F = F[ch]
                if F_des.shape[0] == n_rows:
                    F_des = F_des[ch]
                J = J.take(ch, 0)  # a C-contiguous copy
                dot = True
            else:
                dot = J.flags.c_contiguous or J.flags.f_contiguous
            e = F - F_des
            if len(e) != len(J):
                raise ValueError(
                    f"F, F_des: expected {J.shape[0]} selected channels, got error of shape "
                    f"{e.shape}"
                )
            if self._fast and dot:  # scalar gains, eq. 5 as written, no variance shaping
                # = K1 K2 J^T e; a float64 error times the gain as a 0-d array: the same product
                # as times the float, dispatched faster (NumPy 2 keeps another dtype's own type)
                w = e * self._gain0d if e.dtype is _F64 else self._scalar_gain * e
                z = w.dot(J)
            else:
                z = self._general(J, J_full, e, sigma, dot and self._gains_contiguous)
            if not math.isfinite(sum(z.tolist())):
                _raise_non_finite(J, F, F_des)
            return z
        except (TypeError, ValueError, OverflowError) as exc:
            _name_a_wrong_type(exc, J=J, F=F, F_des=F_des)
            raise

    def _general(
        self,
        J: NDArray[np.float64],
        J_full: NDArray[np.float64],
        e: NDArray[np.float64],
        sigma: ArrayLike | None,
        dot: bool,
    ) -> NDArray[np.float64]:
        """Return ``zeta`` on the general path (matrix gains, shaping, pseudo-inverse, strides).

        ``dot``: every operand is contiguous, so ``ndarray.dot`` gives what ``@`` gives.
        """
        if self._shaped:
            e = self._shape(e, sigma, J.shape[0] if self.channels is None else J_full.shape[0])
        if self._pinv:
            if not np.all(np.isfinite(J_full)):
                raise ValueError("J: expected finite values (found NaN or inf)")
            return self._damped_pinv(J_full, e)
        mm = np.ndarray.dot if dot else np.matmul
        if self._scalar_gain is not None:
            return mm(self._scalar_gain * e, J)  # = K1 K2 J^T e
        K1, K2 = self.K1, self.K2
        z = mm(K2 * e if isinstance(K2, float) else mm(K2, e), J)
        if isinstance(K1, float):
            return K1 * z
        if K1.shape[0] != z.shape[0]:
            raise ValueError(f"K1: expected size {z.shape[0]} (the joints of J), got {K1.shape[0]}")
        return mm(K1, z)

    def _shape(self, e: NDArray[np.float64], sigma: ArrayLike, n_rows: int) -> NDArray[np.float64]:
        """Apply the dead-band and the scaling to the error (the variance-aware slow path)."""
        ch = self.channels
        if ch is not None and sigma is not None:
            a = np.asarray(sigma, dtype=np.float64)
            if a.shape == (n_rows,) and n_rows != ch.size:
                sigma = a[ch]
            elif a.shape == (n_rows, n_rows) and n_rows != ch.size:
                sigma = a[np.ix_(ch, ch)]
        return _variance_shaped_error(
            e, sigma, self.variance_scaling, self.sigma_ref, self.deadband_k
        )

    def _damped_pinv(self, J: NDArray[np.float64], e: NDArray[np.float64]) -> NDArray[np.float64]:
        if not isinstance(self.K1, float) and self.K1.shape[0] != J.shape[1]:
            raise ValueError(
                f"K1: expected size {J.shape[1]} (the joints of J), got {self.K1.shape[0]}"
            )
        w = self.K2 * e if isinstance(self.K2, float) else self.K2 @ e
        if self.channels is not None:
            E = np.zeros(J.shape[0])
            E[self.channels] = w
        else:
            E = w
        A = J @ J.T
        A[np.diag_indices_from(A)] += self.damping
        z = J.T @ np.linalg.solve(A, E)
        return self.K1 * z if isinstance(self.K1, float) else self.K1 @ z

    def __repr__(self) -> str:
        """Return the constructor call with the current parameters."""
        extra = "" if self.mapping == "transpose" else f", mapping={self.mapping!r}"
        if self.variance_scaling is not None:
            extra += f", variance_scaling={self.variance_scaling!r}, sigma_ref={self.sigma_ref!r}"
        if self.deadband_k is not None:
            extra += f", deadband_k={self.deadband_k!r}"
        return f"ForceCoupling(K1={self.K1!r}, K2={self.K2!r}, channels={self.channels!r}{extra})"


def _name_a_wrong_type(exc: BaseException, **args: ArrayLike) -> None:
    """Raise a ValueError naming the argument that is not a real array (slow path).

    Called with the exception a call raised; returns (the caller re-raises it) when every
    argument is a real numeric array, i.e. when the exception already names the problem.
    """
    if isinstance(exc, ValueError) and str(exc).split(":")[0] in (*args, "F, F_des", "K1"):
        return  # one of our own messages
    for name, a in args.items():
        if _is_complex(a):
            raise ValueError(f"{name}: expected a real array, got complex values") from exc
        try:
            arr = np.asarray(a, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            raise ValueError(f"{name}: expected a real numeric array, got {a!r}") from exc
        if isinstance(a, np.ndarray) and a.dtype.kind not in "fiub":
            raise ValueError(f"{name}: expected a real numeric array, got dtype {a.dtype}") from exc
        del arr


def _raise_non_finite(J: NDArray, F: NDArray, F_des: NDArray) -> None:
    """Name the input that made the coupling term non-finite (the slow path of a call)."""
    for name, a in (("J", J), ("F", F), ("F_des", F_des)):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name}: expected finite values (found NaN or inf)")
    raise ValueError("F, F_des, J: the coupling term overflowed (finite inputs, infinite result)")
