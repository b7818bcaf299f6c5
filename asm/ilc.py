r"""The learned feed-forward term: iterative learning of pose offsets over the phase.

Abu-Dakka et al. (2015), used by Kramberger et al. 2016, §III-C, learn from the on-line
error feedback a feed-forward term for the task at the query being executed: the offsets the
admittance law had to produce in one execution are encoded over the movement's progress and
added, from the start, to the next execution at the same query. The measured forces then come
closer to the expected ones, the admittance law has less to correct and phase stopping slows
the movement less: error and execution time shrink from one execution to the next.

Encoding: the offsets ``delta(s)`` (n_dims channels, e.g. 3 position offsets in m and 3
rotation-vector offsets in rad) are represented by normalised Gaussian radial basis functions
of the progress ``s`` in ``[0, 1]`` (a partition of unity, so a constant offset is represented
exactly):

.. math::

    \phi_j(s) = \frac{\psi_j(s)}{\sum_l \psi_l(s)}, \quad
    \psi_j(s) = \exp(-h (s - c_j)^2), \quad ff(s) = \Phi(s) W.

Update after execution ``k`` with the residual offsets ``a_k(s)`` that the feedback had to add on
top of the feed-forward:

.. math::

    W_{k+1} = (1 - \lambda) W_k + \gamma\, \mathrm{encode}(a_k),

``gamma`` the learning gain, ``lambda`` the forgetting factor, ``encode`` a (lightly
regularised) least-squares fit of the RBF weights to the samples ``(s_t, a_k(s_t))``.

On a repeated linear plant whose feedback leaves the residual ``a_k = c (d - ff_k)`` (``c`` in
``(0, 1]`` the fraction of the remaining correction the feedback achieves, ``d`` the offset the
task needs, inside the RBF span) the weights converge geometrically,
``W_k - W* = (1 - lambda - gamma c)^k (W_0 - W*)``, to ``W* = gamma c W_d / (lambda + gamma c)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm._checks import check_scalar
from asm.quaternion import _is_complex

__all__ = ["IterativeOffsetLearner"]

#: Upper bounds of the hyper-parameters (see :class:`IterativeOffsetLearner`).
N_BASIS_MAX = 10_000
N_DIMS_MAX = 1_000
WIDTH_RANGE = (1e-3, 1e3)
RIDGE_MAX = 1e6
#: Largest accepted magnitude of a progress value given to the learner (its domain is
#: [0, 1]; beyond it the feed-forward extrapolates to the nearest basis function's weights).
S_MAX = 1e6
#: Largest accepted magnitude of a learned offset (units of the offsets, m or rad).
OFFSET_MAX = 1e9


def _real(value: ArrayLike, name: str, what: str) -> NDArray[np.float64]:
    """Return ``value`` as a float64 array, or raise ValueError naming ``name``."""
    if _is_complex(value) or isinstance(value, str | bytes) or value is None:
        raise ValueError(f"{name}: expected {what}, got {value!r}")
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"{name}: expected {what}, got {value!r}") from exc


def _integral(value, name: str, low: int, high: int) -> int:
    """``value`` as an int in ``[low, high]``; integral floats (``25.0``) are accepted."""
    try:
        ok = not isinstance(value, bool) and int(value) == value and low <= value <= high
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise ValueError(f"{name}: expected an integer in [{low}, {high}], got {value!r}")
    return int(value)


class IterativeOffsetLearner:
    """Feed-forward pose offsets learned over the phase from repeated executions.

    Parameters
    ----------
    n_basis : int, default=25
        Number of radial basis functions over the progress ``s`` in ``[0, 1]``; in
        [2, 10000].
    gain : float, default=1.0
        Learning gain ``gamma`` (dimensionless), in ``(0, 2)`` for a stable update on a plant
        whose feedback removes the whole residual.
    forgetting : float, default=0.0
        Forgetting factor ``lambda`` in ``[0, 1)``: the share of the learned weights dropped at
        every update (robustness to noise and to a changing plant).
    n_dims : int, default=6
        Number of offset channels (``[dp (m), drot (rad)]`` by default), in [1, 1000].
    width : float, default=1.0
        Basis width relative to the centre spacing: ``h = 1 / (2 (width * spacing)^2)``; in
        [1e-3, 1e3].
    ridge : float, default=1e-6
        Tikhonov regularisation of the least-squares encoding, relative to the mean diagonal
        of ``Phi^T Phi`` (keeps bases that the samples barely touch at zero); in [0, 1e6].

    Raises
    ------
    ValueError
        If a parameter is outside its range (the message names it); a call with a progress
        value that is not finite, or an update with bad samples, leaves the weights as they
        were.

    Attributes
    ----------
    weights_ : ndarray of shape (n_basis, n_dims)
        The learned feed-forward weights ``W`` (units of the offsets).
    n_updates_ : int
        Executions learned from so far.
    history_ : list of dict
        Per update: ``rms_residual`` (RMS of the residual offsets learned from) and
        ``rms_feedforward`` (RMS of the feed-forward after the update, over a uniform grid).

    References
    ----------
    Kramberger et al. 2016, §III-C (the learned feed-forward term, after Abu-Dakka et al.
    2015).

    Examples
    --------
    >>> import numpy as np
    >>> from asm import IterativeOffsetLearner
    >>> ilc = IterativeOffsetLearner(n_basis=10, gain=0.5, n_dims=1)
    >>> s = np.linspace(0.0, 1.0, 50)
    >>> for _ in range(3):  # the feedback adds what the feed-forward still lacks of 1 mm
    ...     _ = ilc.update(s, 1e-3 - ilc(s))
    >>> print(np.round(ilc(0.5) * 1e3, 3), ilc.n_updates_)
    [0.875] 3
    """

    def __init__(
        self,
        n_basis: int = 25,
        gain: float = 1.0,
        forgetting: float = 0.0,
        n_dims: int = 6,
        width: float = 1.0,
        ridge: float = 1e-6,
    ) -> None:
        n_basis = _integral(n_basis, "n_basis", 2, N_BASIS_MAX)
        gain = check_scalar(gain, "gain", high=2.0, high_open=True)
        forgetting = check_scalar(
            forgetting, "forgetting", high=1.0, low_open=False, high_open=True
        )
        n_dims = _integral(n_dims, "n_dims", 1, N_DIMS_MAX)
        width = check_scalar(
            width, "width", low=WIDTH_RANGE[0], high=WIDTH_RANGE[1], low_open=False
        )
        ridge = check_scalar(ridge, "ridge", high=RIDGE_MAX, low_open=False)
        self.n_basis = n_basis
        self.gain = gain
        self.forgetting = forgetting
        self.n_dims = n_dims
        self.width = width
        self.ridge = ridge
        self.centers_ = np.linspace(0.0, 1.0, self.n_basis)
        spacing = 1.0 / (self.n_basis - 1)
        self.h_ = 1.0 / (2.0 * (self.width * spacing) ** 2)
        self.reset()

    def reset(self) -> None:
        """Forget everything learned (zero feed-forward)."""
        self.weights_ = np.zeros((self.n_basis, self.n_dims))
        self.n_updates_ = 0
        self.history_: list[dict] = []

    # ---------------------------------------------------------------------------------------
    def basis(self, s: ArrayLike) -> NDArray[np.float64]:
        """Normalised basis ``Phi(s)``, shape ``(n_samples, n_basis)`` (rows sum to 1).

        ``s``: progress values, finite and of magnitude at most ``S_MAX`` (1e6). Far outside
        [0, 1], where every basis function underflows, the row is computed relative to the
        nearest centre (the nearest basis function's weight tends to 1).
        """
        s = np.atleast_1d(_real(s, "s", "finite progress values"))
        if not np.all(np.isfinite(s)) or np.any(np.abs(s) > S_MAX):
            raise ValueError(f"s: expected finite progress values of magnitude <= {S_MAX:g}")
        if s.ndim != 1:
            raise ValueError(f"s: expected a scalar or a 1-D array, got shape {s.shape}")
        d = -self.h_ * (s[:, None] - self.centers_[None, :]) ** 2
        psi = np.exp(d)
        tot = psi.sum(axis=1, keepdims=True)
        if not np.all(tot > 1e-300):  # underflow: relative to the largest exponent
            psi = np.exp(d - d.max(axis=1, keepdims=True))
            tot = psi.sum(axis=1, keepdims=True)
        return psi / tot

    def _check(self, s: ArrayLike, offsets: ArrayLike) -> tuple[NDArray, NDArray]:
        s = _real(s, "s", "a 1-D array of progress values in [0, 1]")
        off = _real(offsets, "offsets", f"a real array of shape (n_samples, {self.n_dims})")
        if s.ndim != 1 or s.size < 2:
            raise ValueError(
                f"s: expected a 1-D array of at least 2 progress values, got {s.shape}"
            )
        if not np.all(np.isfinite(s)) or s.min() < 0 or s.max() > 1:
            raise ValueError("s: expected finite progress values in [0, 1]")
        if off.ndim == 1 and self.n_dims == 1:
            off = off[:, None]
        if off.shape != (s.size, self.n_dims):
            raise ValueError(
                f"offsets: expected shape ({s.size}, {self.n_dims}) (one row per progress "
                f"value), got {off.shape}"
            )
        if not np.all(np.isfinite(off)):
            raise ValueError("offsets: expected finite values")
        if np.any(np.abs(off) > OFFSET_MAX):
            raise ValueError(f"offsets: expected values of magnitude <= {OFFSET_MAX:g}")
        return s, off

    def encode(self, s: ArrayLike, offsets: ArrayLike) -> NDArray[np.float64]:
        """Least-squares RBF weights of offsets sampled at progress ``s``.

        Parameters
        ----------
        s : array of shape (n_samples,)
            Progress values in ``[0, 1]``.
        offsets : array of shape (n_samples, n_dims)
            Offsets at those progress values.

        Returns
        -------
        ndarray of shape (n_basis, n_dims)
        """
        s, off = self._check(s, offsets)
        P = self.basis(s)
        G = P.T @ P
        lam = self.ridge * float(np.trace(G)) / self.n_basis
        return np.linalg.solve(G + lam * np.eye(self.n_basis), P.T @ off)

    def update(self, s: ArrayLike, offsets: ArrayLike) -> IterativeOffsetLearner:
        """Learn from one execution: ``W <- (1 - lambda) W + gamma encode(offsets)``.

        Parameters
        ----------
        s : array of shape (n_samples,)
            Progress of the execution at each control period, in ``[0, 1]``.
        offsets : array of shape (n_samples, n_dims)
            The residual offsets the on-line feedback added on top of the feed-forward.

        Returns
        -------
        self
        """
        s, off = self._check(s, offsets)
        self.weights_ = (1.0 - self.forgetting) * self.weights_ + self.gain * self.encode(s, off)
        self.n_updates_ += 1
        grid = self(np.linspace(0.0, 1.0, 201))
        self.history_.append(
            {
                "rms_residual": float(np.sqrt(np.mean(off**2))),
                "rms_feedforward": float(np.sqrt(np.mean(grid**2))),
            }
        )
        return self

    def __call__(self, s: ArrayLike) -> NDArray[np.float64]:
        """Feed-forward offsets at progress ``s``.

        A scalar ``s`` gives shape ``(n_dims,)`` (the control-loop fast path: the only check
        is that ``s`` is a finite number of magnitude at most ``S_MAX``); an array gives
        ``(n_samples, n_dims)``. Outside [0, 1] the feed-forward extrapolates smoothly to the
        weights of the nearest basis function.
        """
        if type(s) is not float:
            if isinstance(s, list | tuple | np.ndarray) and np.ndim(_real(s, "s", "progress")):
                return self.basis(s) @ self.weights_
            s = check_scalar(s, "s", low=-S_MAX, high=S_MAX, low_open=False)
        if not -S_MAX <= s <= S_MAX:  # also NaN
            raise ValueError(f"s: expected a finite progress value within {S_MAX:g}, got {s!r}")
        d = -self.h_ * (s - self.centers_) ** 2
        psi = np.exp(d)
        tot = float(psi.sum())
        if not tot > 1e-300:  # every basis underflowed (far outside [0, 1])
            psi = np.exp(d - d.max())
            tot = float(psi.sum())
        return (psi / tot) @ self.weights_

    # persistence protocol (asm.persistence)
    def _get_state(self) -> tuple[dict[str, np.ndarray], dict]:
        meta = {
            "n_basis": self.n_basis,
            "gain": self.gain,
            "forgetting": self.forgetting,
            "n_dims": self.n_dims,
            "width": self.width,
            "ridge": self.ridge,
            "n_updates": self.n_updates_,
        }
        return {"weights": self.weights_}, meta

    @classmethod
    def _from_state(cls, arrays: dict[str, np.ndarray], meta: dict) -> IterativeOffsetLearner:
        try:
            obj = cls(
                n_basis=meta["n_basis"],
                gain=meta["gain"],
                forgetting=meta["forgetting"],
                n_dims=meta["n_dims"],
                width=meta["width"],
                ridge=meta["ridge"],
            )
            w = _real(arrays["weights"], "weights", "a real array")
            n_updates = _integral(meta["n_updates"], "n_updates", 0, 2**53)
        except KeyError as exc:
            raise ValueError(f"IterativeOffsetLearner state: missing entry {exc}") from None
        except ValueError as exc:
            raise ValueError(f"IterativeOffsetLearner state: {exc}") from None
        if w.shape != (obj.n_basis, obj.n_dims) or not np.all(np.isfinite(w)):
            raise ValueError(
                f"IterativeOffsetLearner state: weights must be finite of shape "
                f"({obj.n_basis}, {obj.n_dims}), got {w.shape}"
            )
        obj.weights_ = w
        obj.n_updates_ = n_updates
        return obj

    def __repr__(self) -> str:
        """Return the constructor call with the main parameters."""
        return (
            f"IterativeOffsetLearner(n_basis={self.n_basis}, gain={self.gain}, "
            f"forgetting={self.forgetting}, n_dims={self.n_dims})"
        )
