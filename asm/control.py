"""The control-loop fast path: one period of a Cartesian DMP with admittance offsets.

Kramberger et al. 2016, §III-C: each control period the wrench error (tool frame) is rotated
by the current tool orientation (eqs. 14-15) and drives an
:class:`~asm.admittance.AdmittanceAdapter`; its position and orientation offsets, plus any
learned feed-forward offsets, are added to the next pose of the
:class:`~asm.dmp.CartesianDMP` (:func:`~asm.admittance.apply_offsets`). :class:`AdmittanceLoop`
is that period as one operation of ``asm``:

- with the library's own adapter and Cartesian DMP (their ``step`` not overridden) and no
  :meth:`~asm.dmp.CartesianDMP.set_offset` offsets, it is one call of a compiled kernel
  (:mod:`asm._control_kernels`, numba when installed) on the adapter's and the DMP's state,
  built from the kernels their ``step`` methods call: the same arithmetic, in the same order;
- otherwise it is the composition of the public steps: ``adapter.step``, ``dmp.step`` and
  :func:`~asm.admittance.apply_offsets`.

This module is the one place outside :mod:`asm.dmp` and :mod:`asm.admittance` that reads
their state arrays (the DMP's run record, the adapter's state and discretisation): the
fused period is theirs together, so it lives in ``asm`` and callers (``sim``) use only this
public class.

References
----------
Kramberger et al. 2016, §III-C, eqs. 14-15.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm import _control_kernels as _ck
from asm._checks import check_scalar
from asm.admittance import DT_MAX, AdmittanceAdapter, apply_offsets, quat_to_matrix
from asm.dmp import CartesianDMP

__all__ = ["AdmittanceLoop"]

_NO_FF = np.zeros(6)  # no feed-forward (writable: numba types read-only arrays apart)
_SHAPE6 = (6,)
_COMMAND_SIZE = _ck.COMMAND_SIZE  # command, DMP pose, offsets, adapter offsets (26,)


def _fusable(adapter: Any, dmp: Any) -> bool:
    """Whether both parts are the library's own (their ``step`` not overridden)."""
    return (
        type(adapter).step is AdmittanceAdapter.step
        and isinstance(dmp, CartesianDMP)
        and type(dmp).step is CartesianDMP.step
        and type(dmp)._integrate is CartesianDMP._integrate
    )


def _array(a: Any, name: str, n: int) -> NDArray[np.float64]:
    """Return ``a`` as a float64 array of shape (n,) (a ValueError naming it otherwise)."""
    try:
        v = np.ascontiguousarray(a, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"{name}: expected {n} real numbers, got {a!r}") from exc
    if v.shape != (n,):
        raise ValueError(f"{name}: expected shape ({n},), got {v.shape}")
    return v


class AdmittanceLoop:
    """One control period of a Cartesian DMP adapted by an admittance law (§III-C).

    Parameters
    ----------
    adapter : AdmittanceAdapter
        The admittance law; its state advances by one period per call (reset it, and the
        DMP, before an execution).
    dmp : CartesianDMP
        The fitted movement; its step-wise execution advances by ``dt_dmp`` per call
        (started at rest by ``dmp.reset()`` when it has none).
    dt : float
        Control period (s), in (0, 10]: the adapter's interval.
    fused : bool, optional
        ``None`` (default): one kernel whenever the parts allow it (see Notes). ``False``:
        always the composition of the public steps (the reference the fused period equals).
        ``True``: require the kernel (ValueError when the parts are not the library's own).

    Attributes
    ----------
    fused : bool
        Whether the period is the fused kernel (when no ``set_offset`` offsets are set).

    Raises
    ------
    ValueError
        If ``dt`` is outside (0, 10] s, the adapter's discretisation over ``dt`` is not
        finite, or ``fused=True`` with an adapter or DMP whose ``step`` is overridden.
    TypeError
        If ``adapter`` lacks ``step``/``reset`` or ``dmp`` lacks ``step``.

    Notes
    -----
    The fused period is one call of :func:`asm._control_kernels.admittance_command` with the
    adapter's state ``(4, 6)`` and discretisation ``(8, 6)`` and the DMP's run record; it
    changes nothing when the rotated error is not finite (the adapter's own ``step`` then
    names the bad input). The DMP's phase-stopping slow-down is the caller's: ``dt_dmp`` is
    the DMP time of the period (``dt / slowdown``).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.admittance import AdmittanceAdapter
    >>> from asm.control import AdmittanceLoop
    >>> from asm.dmp import CartesianDMP
    >>> t = np.linspace(0.0, 1.0, 101)
    >>> poses = np.c_[0.1 * t, 0 * t, 0 * t, np.ones_like(t), 0 * t, 0 * t, 0 * t]
    >>> dmp = CartesianDMP(n_basis=10).fit(t, poses)
    >>> dmp.reset()
    >>> loop = AdmittanceLoop(AdmittanceAdapter(), dmp, dt=0.01)
    >>> cmd, dmp_pose, offsets, adapter_offsets = loop.step(poses[0], np.zeros(6), 0.01)
    >>> bool(np.allclose(cmd, dmp_pose)), offsets.shape
    (True, (6,))
    """

    def __init__(
        self, adapter: AdmittanceAdapter, dmp: CartesianDMP, dt: float, *, fused: bool | None = None
    ) -> None:
        for name, obj, members in (
            ("adapter", adapter, ("step", "reset")),
            ("dmp", dmp, ("step",)),
        ):
            if not all(callable(getattr(obj, m, None)) for m in members):
                raise TypeError(
                    f"{name}: expected an object with {', '.join(members)}, got {obj!r}"
                )
        if fused is not None and not isinstance(fused, bool):
            raise ValueError(f"fused: expected True, False or None, got {fused!r}")
        self.adapter = adapter
        self.dmp = dmp
        self.dt = check_scalar(dt, "dt", high=DT_MAX, unit="s")
        can = _fusable(adapter, dmp)
        if fused and not can:
            raise ValueError(
                "fused: the kernel needs the library's own AdmittanceAdapter and CartesianDMP "
                f"(step not overridden), got {type(adapter).__name__} and {type(dmp).__name__}"
            )
        self.fused = can if fused is None else fused
        # the adapter's discretisation over the (fixed) control period
        self._coef = adapter._discrete(self.dt) if self.fused else None

    def step(
        self,
        tcp: ArrayLike,
        error: ArrayLike,
        dt_dmp: float,
        feedforward: ArrayLike | None = None,
        sigma: ArrayLike | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Advance the admittance law by ``dt`` and the DMP by ``dt_dmp``; return the command.

        Parameters
        ----------
        tcp : array of shape (7,)
            Current tool pose ``[x, y, z, qw, qx, qy, qz]`` (m, unit quaternion): its
            orientation rotates the error (eqs. 14-15).
        error : array of shape (6,)
            ``expected - measured`` wrench in the tool frame (N, N·m).
        dt_dmp : float
            DMP time to integrate (s), > 0.
        feedforward : array of shape (6,), optional
            Learned offsets ``[dp (m), drot (rad)]`` added to the adapter's (not fed back).
        sigma : array of shape (6,) or (6, 6), optional
            The wrench's predicted standard deviation or covariance, for the adapter's
            variance-aware options (ignored without them).

        Returns
        -------
        command : ndarray of shape (7,)
            The DMP's next pose with the offsets applied (:func:`~asm.admittance.apply_offsets`).
        dmp_pose : ndarray of shape (7,)
            The DMP's own next pose (with any ``set_offset`` offsets).
        offsets : ndarray of shape (6,)
            Total offsets ``[dp (m), drot (rad)]``: the adapter's plus ``feedforward``.
        adapter_offsets : ndarray of shape (6,)
            The adapter's offsets after this period.

        Raises
        ------
        ValueError
            Naming the argument, for a ``tcp``, ``error`` or ``feedforward`` of the wrong shape,
            non-finite errors or a bad ``dt_dmp`` or ``sigma`` (as ``adapter.step`` and
            ``dmp.step`` do); the adapter's state is then unchanged.
        """
        # the kernel reads tcp[3:7]; the error's shape is checked by its products (a wrong
        # one raises before any change, and is then named below)
        if type(tcp) is not np.ndarray or len(tcp) != 7:
            tcp = _array(tcp, "tcp", 7)
        if type(error) is not np.ndarray:
            error = _array(error, "error", 6)
        if feedforward is None:
            ff = _NO_FF
        elif type(feedforward) is not np.ndarray or feedforward.shape != _SHAPE6:
            ff = feedforward = _array(feedforward, "feedforward", 6)
        else:
            ff = feedforward
        r = self.dmp._run
        if not self.fused or r is None or r.dy is not None or r.dyd is not None:
            return self._composed(tcp, _array(error, "error", 6), dt_dmp, feedforward, ff, sigma)
        ad = self.adapter
        # arrays of another layout or dtype get a compiled version of their own
        err = error
        if ad._shaped:  # the variance-aware shaping (Python, before the kernel)
            err = _array(error, "error", 6)
            err = np.concatenate(ad._shape(err[:3], err[3:], sigma))
        r, P, k, inv, _ = self.dmp._prepare(dt_dmp, None, None, 1.0)
        out = np.empty(_COMMAND_SIZE)
        try:
            n, r.x = _ck.admittance_command(
                tcp, err, ad.sign, self.dt, ad.max_offset, ad._st, self._coef, ff,
                r.W, r.Wext, r.Q, P, r.q, r.x, k, r.m, inv, r.ab_tau2, out,
            )  # fmt: skip
        except Exception:  # numba's typing or shape errors: nothing changed; name the input
            _array(tcp, "tcp", 7)
            _array(error, "error", 6)
            raise
        if n:
            if n < 0:  # nothing changed: the adapter's own step names the bad input
                ad.step(self.dt, err[:3], err[3:], quat_to_matrix(tcp[3:7].tolist()))
                raise ValueError("error: expected finite errors")  # pragma: no cover
            ad.n_saturated_ += n
        r.t += dt_dmp
        return out[:7], out[7:14], out[14:20], out[20:]

    def _composed(self, tcp, error, dt_dmp, feedforward, ff, sigma):
        """:meth:`step` by ``adapter.step``, ``dmp.step`` and :func:`apply_offsets`."""
        R = quat_to_matrix(tcp[3:7].tolist())
        dp, drot = self.adapter.step(self.dt, error[:3], error[3:], R, sigma=sigma)
        ad_off = np.concatenate([dp, drot])
        # never modified in place, so no copy is needed
        off = ad_off if feedforward is None else ad_off + ff
        pose_d, _, _ = self.dmp.step(dt_dmp)
        cmd = apply_offsets(pose_d, off[:3], off[3:])
        return cmd, pose_d, off, ad_off
