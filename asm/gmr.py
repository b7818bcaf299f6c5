"""Closed-form Gaussian mixture regression (GMR), Girgin and Ugur, eqs. 7–9.

A Gaussian mixture over joint vectors ``z = (x, y)`` with priors ``pi_i``, means ``mu_i`` and
covariances ``Sigma_i`` (eq. 7, split into input ``x`` and output ``y`` blocks) gives the
conditional distribution of ``y`` given ``x`` as another mixture:

- weights (eq. 9) ``h_i(x) = pi_i N(x; mu_i^x, Sigma_i^xx) / sum_j pi_j N(x; mu_j^x, Sigma_j^xx)``,
  computed in log space (log-sum-exp) so that queries far from every component give finite
  weights instead of ``0 / 0``;
- per-component conditional means ``m_i(x) = mu_i^y + Sigma_i^yx (Sigma_i^xx)^-1 (x - mu_i^x)``
  and covariances ``C_i = Sigma_i^yy - Sigma_i^yx (Sigma_i^xx)^-1 Sigma_i^xy``;
- the conditional mean (eq. 8) ``E[y | x] = sum_i h_i(x) m_i(x)``;
- the conditional covariance of the whole mixture (law of total covariance)
  ``Cov[y | x] = sum_i h_i(x) (C_i + m_i m_i^T) - E[y | x] E[y | x]^T``.

Two entry points:

- :class:`GaussianMixtureRegression` precomputes everything that does not depend on the query
  (Cholesky factors, regression matrices, log normalisers) for a fixed mixture and evaluates
  many queries at once (vectorised, no Python loop over queries);
- :class:`ScalarInputGMR` is the fast path for a scalar input (the progress ``s`` of a
  movement): per component it stores the log-density as a quadratic in ``s``, the line
  ``a_i + b_i s`` and ``C_i``, so that one query costs a handful of small numpy operations
  and one range check of ``s`` in ``[0, 1]``. It is what ``profile(params)`` of the GMR-based
  estimators returns.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import linalg

from asm._checks import MAGNITUDE_MAX, check_magnitude
from asm._profile_base import progress_array, progress_error

__all__ = ["GaussianMixtureRegression", "ScalarInputGMR", "check_mixture"]

_LOG_2PI = float(np.log(2.0 * np.pi))


def check_mixture(
    priors: ArrayLike, means: ArrayLike, covariances: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Validate mixture parameters and return them as float64 arrays.

    Parameters
    ----------
    priors : array-like of shape (n_components,)
        Non-negative mixture weights with a positive sum; they are normalised to sum to 1.
    means : array-like of shape (n_components, n_features)
        Component means.
    covariances : array-like of shape (n_components, n_features, n_features)
        Symmetric positive-definite component covariances.

    Returns
    -------
    priors, means, covariances : ndarray

    Raises
    ------
    ValueError
        If an argument is not real numbers, shapes disagree, values are not finite, means
        exceed :data:`asm._checks.MAGNITUDE_MAX` (covariances its square) in magnitude,
        priors are negative or all zero, or a covariance is not symmetric positive definite
        (the message names the argument and the component).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.gmr import check_mixture
    >>> priors, means, covs = check_mixture([1.0], [[0.0, 1.0]], [np.eye(2)])
    >>> print(priors.dtype, means.shape, covs.shape)
    float64 (1, 2) (1, 2, 2)
    >>> check_mixture([1.0], [[0.0, 1.0]], [-np.eye(2)])
    Traceback (most recent call last):
        ...
    ValueError: covariances: component 0 is not positive ...
    """
    priors = _real(priors, "priors")
    means = _real(means, "means")
    covariances = _real(covariances, "covariances")
    if means.ndim != 2 or means.shape[0] == 0 or means.shape[1] == 0:
        raise ValueError(f"means: expected shape (n_components, n_features), got {means.shape}")
    k, d = means.shape
    if priors.shape != (k,):
        raise ValueError(f"priors: expected shape ({k},), got {priors.shape}")
    if covariances.shape != (k, d, d):
        raise ValueError(f"covariances: expected shape ({k}, {d}, {d}), got {covariances.shape}")
    for name, a in (("priors", priors), ("means", means), ("covariances", covariances)):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name}: expected finite values, got NaN or inf")
    check_magnitude(means, "means")
    check_magnitude(covariances, "covariances", bound=MAGNITUDE_MAX**2)
    if np.any(priors < 0) or priors.sum() <= 0:
        raise ValueError("priors: expected non-negative weights with a positive sum")
    for i in range(k):
        c = covariances[i]
        if not np.allclose(c, c.T, rtol=1e-10, atol=1e-12 * max(1.0, np.abs(c).max())):
            raise ValueError(f"covariances: component {i} is not symmetric")
        try:
            linalg.cholesky(c, lower=True)
        except linalg.LinAlgError as exc:
            raise ValueError(
                f"covariances: component {i} is not positive definite; regularise it "
                f"(e.g. add a small multiple of the identity)"
            ) from exc
    return priors / priors.sum(), means, covariances


def _real(a: ArrayLike, name: str) -> NDArray[np.float64]:
    """Return ``a`` as float64, or raise a ``ValueError`` naming ``name``.

    Strings, complex numbers, objects, ragged nesting and integers beyond the float range are
    refused.
    """
    what = f"{name}: expected an array of real numbers, got {repr(a)[:60]}"
    if isinstance(a, str | bytes):
        raise ValueError(what)
    try:
        is_complex = np.iscomplexobj(a)
        out = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(what) from exc
    if is_complex:
        raise ValueError(what)
    return out


def _indices(in_idx: ArrayLike, d: int) -> NDArray[np.int_]:
    """Input indices as a 1-D int array, or a ``ValueError`` naming ``in_idx``."""
    try:
        a = np.atleast_1d(np.asarray(in_idx))
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"in_idx: expected integer indices, got {repr(in_idx)[:60]}") from exc
    if a.dtype.kind not in "iu":
        raise ValueError(f"in_idx: expected integer indices in [0, {d}), got {repr(in_idx)[:60]}")
    return a.astype(int)


class GaussianMixtureRegression:
    """Conditional distribution ``p(y | x)`` of a fixed Gaussian mixture (eqs. 7–9).

    Parameters
    ----------
    priors : array-like of shape (n_components,)
        Mixture weights ``pi_i`` (normalised internally).
    means : array-like of shape (n_components, n_features)
        Joint means ``mu_i``.
    covariances : array-like of shape (n_components, n_features, n_features)
        Joint covariances ``Sigma_i``, symmetric positive definite.
    in_idx : array-like of int
        Indices of the input dimensions ``x``; the remaining dimensions, in increasing order,
        are the outputs ``y``.

    Notes
    -----
    Everything independent of the query is precomputed at construction; :meth:`predict`
    is vectorised over queries.

    References
    ----------
    .. [1] H. Girgin and E. Ugur, "Towards generalizable associative skill
           memories", §II-D, eqs. 7-9.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.gmr import GaussianMixtureRegression
    >>> priors = [0.5, 0.5]
    >>> means = [[0.0, 0.0], [1.0, 10.0]]  # (x, y) per component
    >>> covs = [np.eye(2) * 0.01, np.eye(2) * 0.01]
    >>> gmr = GaussianMixtureRegression(priors, means, covs, in_idx=[0])
    >>> print(np.round(gmr.predict([[0.0], [0.5], [1.0]]).ravel(), 3))
    [ 0.  5. 10.]
    """

    def __init__(
        self,
        priors: ArrayLike,
        means: ArrayLike,
        covariances: ArrayLike,
        in_idx: ArrayLike,
    ) -> None:
        priors, means, covariances = check_mixture(priors, means, covariances)
        k, d = means.shape
        in_idx = _indices(in_idx, d)
        if in_idx.ndim != 1 or in_idx.size == 0 or in_idx.size >= d:
            raise ValueError(
                f"in_idx: expected between 1 and {d - 1} input indices, got {in_idx.tolist()}"
            )
        if np.any(in_idx < 0) or np.any(in_idx >= d) or np.unique(in_idx).size != in_idx.size:
            raise ValueError(f"in_idx: expected distinct indices in [0, {d}), got {in_idx}")
        out_idx = np.setdiff1d(np.arange(d), in_idx)
        self.in_idx = in_idx
        self.out_idx = out_idx
        self.n_components = k
        dx, dy = in_idx.size, out_idx.size
        self.n_inputs, self.n_outputs = dx, dy

        sxx = covariances[np.ix_(np.arange(k), in_idx, in_idx)]
        syx = covariances[np.ix_(np.arange(k), out_idx, in_idx)]
        syy = covariances[np.ix_(np.arange(k), out_idx, out_idx)]
        self.mu_x = means[:, in_idx]  # (k, dx)
        self.mu_y = means[:, out_idx]  # (k, dy)
        # inverse Cholesky factors L^-1 of Sigma_xx, so that maha = |L^-1 (x - mu)|^2
        self._linv = np.empty((k, dx, dx))
        self.coef = np.empty((k, dy, dx))  # Sigma_yx Sigma_xx^-1
        self.cond_cov = np.empty((k, dy, dy))  # Sigma_yy - Sigma_yx Sigma_xx^-1 Sigma_xy
        log_det = np.empty(k)
        for i in range(k):
            chol = linalg.cholesky(sxx[i], lower=True)
            self._linv[i] = linalg.solve_triangular(chol, np.eye(dx), lower=True)
            log_det[i] = 2.0 * np.sum(np.log(np.diag(chol)))
            self.coef[i] = linalg.cho_solve((chol, True), syx[i].T).T
            c = syy[i] - self.coef[i] @ syx[i].T
            self.cond_cov[i] = 0.5 * (c + c.T)
        with np.errstate(divide="ignore"):
            log_pi = np.log(priors)
        # log of pi_i times the normaliser of N(x; mu_i^x, Sigma_i^xx)
        self.log_norm = log_pi - 0.5 * (dx * _LOG_2PI + log_det)

    def weights(self, X: ArrayLike) -> NDArray[np.float64]:
        """Responsibilities ``h_i(x)`` of eq. 9.

        Parameters
        ----------
        X : array-like of shape (n_queries, n_inputs)

        Returns
        -------
        ndarray of shape (n_queries, n_components)
            Rows sum to 1.
        """
        X = self._check_x(X)
        return self._weights(X)

    def _weights(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        diff = X[:, None, :] - self.mu_x[None, :, :]  # (n, k, dx)
        z = np.einsum("kij,nkj->nki", self._linv, diff)
        log_w = self.log_norm[None, :] - 0.5 * np.einsum("nki,nki->nk", z, z)
        log_w -= log_w.max(axis=1, keepdims=True)
        w = np.exp(log_w)
        w /= w.sum(axis=1, keepdims=True)
        return w

    def predict(
        self, X: ArrayLike, *, return_cov: bool = False
    ) -> NDArray[np.float64] | tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Conditional mean (eq. 8) and optionally the conditional covariance.

        Parameters
        ----------
        X : array-like of shape (n_queries, n_inputs)
            Input values.
        return_cov : bool, default=False
            Also return the covariance of the conditional mixture.

        Returns
        -------
        mean : ndarray of shape (n_queries, n_outputs)
        cov : ndarray of shape (n_queries, n_outputs, n_outputs)
            Only when ``return_cov`` is true.
        """
        X = self._check_x(X)
        w = self._weights(X)
        diff = X[:, None, :] - self.mu_x[None, :, :]
        m = self.mu_y[None, :, :] + np.einsum("kij,nkj->nki", self.coef, diff)  # (n, k, dy)
        mean = np.einsum("nk,nki->ni", w, m)
        if not return_cov:
            return mean
        second = np.einsum("nk,kij->nij", w, self.cond_cov) + np.einsum("nk,nki,nkj->nij", w, m, m)
        cov = second - mean[:, :, None] * mean[:, None, :]
        cov = 0.5 * (cov + np.swapaxes(cov, 1, 2))
        return mean, cov

    def _check_x(self, X: ArrayLike) -> NDArray[np.float64]:
        X = _real(X, "X")
        if X.ndim == 1 and self.n_inputs == 1:
            X = X[:, None]
        if X.ndim != 2 or X.shape[1] != self.n_inputs:
            raise ValueError(f"X: expected shape (n_queries, {self.n_inputs}), got {np.shape(X)}")
        if not np.all(np.isfinite(X)):
            raise ValueError("X: expected finite values, got NaN or inf")
        return X


class ScalarInputGMR:
    """Fast GMR for one scalar input and a fixed mixture: the control-loop profile ``p(s)``.

    Per component ``i`` it precomputes the log of ``pi_i N(s; mu_i^s, sigma_i^2)`` as the
    quadratic ``q0_i + q1_i s + q2_i s^2``, the regression line ``a_i + b_i s`` (slopes
    ``b_i = Sigma_i^ys / sigma_i^2``) and the conditional covariances ``C_i``. A call costs a
    few small array operations; its only check is that the progress ``s`` is real and lies in
    ``[0, 1]`` (one chained comparison for a scalar), else a ``ValueError`` naming ``s``.

    Parameters
    ----------
    priors, means, covariances
        The joint mixture, as for :class:`GaussianMixtureRegression`.
    in_idx : int, default=0
        Index of the scalar input dimension; the others are the outputs, in order.

    Notes
    -----
    ``p(s)`` with a float returns shape ``(n_outputs,)``; with an array of shape ``(m,)`` it
    returns ``(m, n_outputs)``. :meth:`std` and :meth:`cov` give the conditional standard
    deviation ``(…, n_outputs)`` and covariance ``(…, n_outputs, n_outputs)`` of the mixture;
    :meth:`mean_std` gives both means and standard deviations in one pass.

    References
    ----------
    Those of :class:`GaussianMixtureRegression` (Girgin and Ugur, §II-D, eqs. 7-9).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.gmr import ScalarInputGMR
    >>> p = ScalarInputGMR([0.5, 0.5], [[0.0, 0.0], [1.0, 10.0]], [np.eye(2) * 0.01] * 2)
    >>> print(np.round(p(0.5), 3), np.round(p.std(0.0), 3))
    [5.] [0.1]
    """

    def __init__(
        self,
        priors: ArrayLike,
        means: ArrayLike,
        covariances: ArrayLike,
        in_idx: int = 0,
    ) -> None:
        if isinstance(in_idx, bool) or not isinstance(in_idx, int | np.integer):
            raise ValueError(f"in_idx: expected the integer index of the input, got {in_idx!r}")
        with np.errstate(all="ignore"):  # an overflow shows in the output check below
            self._build(priors, means, covariances, int(in_idx))
        self._check_output()

    def _build(self, priors: ArrayLike, means: ArrayLike, covariances: ArrayLike, in_idx: int):
        g = GaussianMixtureRegression(priors, means, covariances, [in_idx])
        keep = np.isfinite(g.log_norm)  # components with zero prior never contribute
        mu = g.mu_x[keep, 0]
        var_x = np.asarray(covariances, dtype=np.float64)[keep, in_idx, in_idx]
        log_norm = g.log_norm[keep]
        self.n_outputs = g.n_outputs
        # log(pi N(s)) = log_norm - (s - mu)^2 / (2 var) = q0 + q1 s + q2 s^2
        self._q = np.column_stack(
            [log_norm - 0.5 * mu**2 / var_x, mu / var_x, -0.5 / var_x]
        )  # (k, 3)
        b = g.coef[keep, :, 0]  # (k, dy)
        a = g.mu_y[keep] - b * mu[:, None]
        self._a, self._b = a, b
        # [a | b | 1]: one dot with the weights gives sum w a, sum w b and sum w
        self._ab1 = np.column_stack([a, b, np.ones(a.shape[0])])
        self._cond_cov = g.cond_cov[keep]
        self._cond_var = np.einsum("kii->ki", self._cond_cov)
        self._dy = g.n_outputs

    def _check_output(self, n_grid: int = 101) -> None:
        """Refuse a mixture whose regression is not finite on a grid of ``s`` in ``[0, 1]``.

        Finite parameters can still overflow (an input variance of 1e-320 makes
        ``1 / variance`` infinite): the mean, standard deviation and covariance are
        evaluated at ``n_grid`` evenly spaced progress values (both ends included).

        Raises
        ------
        ValueError
            Naming the first progress value with a NaN or infinite result.
        """
        s = np.linspace(0.0, 1.0, n_grid)
        with np.errstate(all="ignore"):
            finite = np.isfinite(self._q).all() and np.isfinite(self._ab1).all()
            if finite:
                mean, std = self.mean_std(s)
                cov = self.cov(s)
                ok = np.isfinite(mean).all(axis=1) & np.isfinite(std).all(axis=1)
                ok &= np.isfinite(cov).reshape(n_grid, -1).all(axis=1)
            else:
                ok = np.zeros(n_grid, dtype=bool)
        if not ok.all():
            bad = float(s[np.flatnonzero(~ok)[0]])
            raise ValueError(
                f"means, covariances: the regression predicts NaN or inf at progress s = "
                f"{bad:g} (an input variance too small for the means, or values out of range)"
            )

    # ------------------------------------------------------------------ scalar fast path
    def __call__(self, s: float | ArrayLike) -> NDArray[np.float64]:
        """Conditional mean at progress ``s`` (float -> (n_outputs,), (m,) -> (m, n_outputs))."""
        if isinstance(s, float | int):
            if not 0.0 <= s <= 1.0:  # False for NaN too
                raise progress_error(s)
            e = self._q @ (1.0, s, s * s)
            w = np.exp(e - e.max())
            v = w @ self._ab1
            dy = self._dy
            return (v[:dy] + s * v[dy : 2 * dy]) / v[-1]
        s_in = progress_array(s)
        s_arr = s_in.reshape(-1)
        w = self._unnormalised(s_arr)
        v = w @ self._ab1  # (m, 2 dy + 1): sum w a, sum w b, sum w
        dy = self._dy
        out = (v[:, :dy] + s_arr[:, None] * v[:, dy : 2 * dy]) / v[:, -1:]
        return out[0] if s_in.ndim == 0 else out

    def _unnormalised(self, s_arr: NDArray[np.float64]) -> NDArray[np.float64]:
        e = np.column_stack([np.ones_like(s_arr), s_arr, s_arr * s_arr]) @ self._q.T
        e -= e.max(axis=1, keepdims=True)
        return np.exp(e, out=e)

    def _weights(self, s: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        s_arr = progress_array(s).reshape(-1)
        w = self._unnormalised(s_arr)
        w /= w.sum(axis=1, keepdims=True)
        return w, s_arr

    def weights(self, s: float | ArrayLike) -> NDArray[np.float64]:
        """Responsibilities ``h_i(s)`` (eq. 9), shape ``(m, n_components)``."""
        return self._weights(s)[0]

    def mean_std(self, s: float | ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Conditional mean and standard deviation at ``s`` (shapes as for ``p(s)``)."""
        if isinstance(s, float | int):
            if not 0.0 <= s <= 1.0:  # False for NaN too
                raise progress_error(s)
            e = self._q @ (1.0, s, s * s)
            w = np.exp(e - e.max())
            w /= w.sum()
            mk = self._a + s * self._b  # (k, dy)
            mean = w @ mk
            var = w @ (self._cond_var + mk * mk) - mean * mean
            return mean, np.sqrt(np.maximum(var, 0.0))
        scalar = np.ndim(s) == 0
        w, s_arr = self._weights(s)
        m = self._a[None] + s_arr[:, None, None] * self._b[None]  # (m, k, dy)
        mean = np.einsum("nk,nki->ni", w, m)
        var = w @ self._cond_var + np.einsum("nk,nki->ni", w, m * m) - mean**2
        std = np.sqrt(np.maximum(var, 0.0))
        if scalar:
            return mean[0], std[0]
        return mean, std

    def std(self, s: float | ArrayLike) -> NDArray[np.float64]:
        """Conditional standard deviation at ``s`` (shapes as for ``p(s)``)."""
        return self.mean_std(s)[1]

    def cov(self, s: float | ArrayLike) -> NDArray[np.float64]:
        """Conditional covariance at ``s``.

        Shape ``(n_outputs, n_outputs)`` for a scalar ``s``, ``(m, n_outputs, n_outputs)``
        for an array of shape ``(m,)``.
        """
        scalar = np.ndim(s) == 0
        w, s_arr = self._weights(s)
        m = self._a[None] + s_arr[:, None, None] * self._b[None]
        mean = np.einsum("nk,nki->ni", w, m)
        cov = (
            np.einsum("nk,kij->nij", w, self._cond_cov)
            + np.einsum("nk,nki,nkj->nij", w, m, m)
            - mean[:, :, None] * mean[:, None, :]
        )
        cov = 0.5 * (cov + np.swapaxes(cov, 1, 2))
        return cov[0] if scalar else cov
