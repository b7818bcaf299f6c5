"""HMM-GMR sensory model (Girgin and Ugur, §II-C/D and §III-C).

The joint sequences ``(s, wrench)`` of the recordings are modelled by a hidden Markov model
with Gaussian emissions (``hmmlearn.hmm.GaussianHMM``, default 10 states with full
covariances), fitted by Baum–Welch with one sequence per recording. The expected wrench at a
progress value ``s`` is then read off by Gaussian mixture regression with ``s`` as input
(eqs. 7–9) over the HMM states, see :mod:`asm.gmr`.

Choices made here (the paper does not state them):

- **Mixture weights.** The GMR weights ``pi_i`` are the normalised expected state occupancies
  ``sum_t gamma_t(i) / T`` of the final E-step over all training samples (``weights_``). They
  are the same statistics the final means were computed from.
- **Initialisation in time order.** The pooled samples, sorted by ``s``, are cut into
  ``n_states`` equal-count segments (equal time segments for uniformly sampled recordings);
  state ``i`` starts at the mean and covariance of segment ``i``. The transition matrix starts
  left-to-right (self-transition ``1 - 1/d_i`` with ``d_i`` the expected number of samples per
  recording in segment ``i``, the rest mostly to ``i + 1`` and a little to every later state);
  backward transitions start at zero and therefore stay zero, so the states are visited in
  index order. The start distribution follows where the recordings begin. No randomness is
  involved; ``random_state`` is kept for API symmetry and passed to hmmlearn.
- **Regularisation in every M-step.** ``reg_covar * I`` is added to every state covariance
  after each M-step (in standardised units, see below); hmmlearn's own ``min_covar`` acts only
  at initialisation, and its ``covars_prior`` adds a constant to *every* matrix entry, so it
  is switched off. A state whose occupancy vanishes keeps its previous parameters.
- **Honest convergence.** ``converged_`` is true only if the last log-likelihood change was
  smaller than ``tol`` in absolute value, within ``n_iter`` iterations (hmmlearn also reports
  convergence when the cap is hit or the likelihood falls). Otherwise a
  :class:`~sklearn.exceptions.ConvergenceWarning` is issued.
- **Standardisation.** EM runs on ``(z - mean) / std`` per column (a constant column keeps
  scale 1), which makes ``reg_covar`` and ``tol`` meaningful across units. After fitting, the
  HMM parameters are mapped back, so ``hmm_`` (and every prediction) is in the original units:
  ``hmm_.means_[:, 0]`` is the progress, ``hmm_.means_[:, 1:]`` the channels.
- **E-step.** hmmlearn's scaled forward-backward recursions run on emission likelihoods
  shifted by their per-frame maximum (exact; several times cheaper than the log-space
  recursions), with a fall-back to log space for a sequence that would underflow; the state
  log-densities are computed for all states in one batched product. BLAS is limited to one
  thread during the fit (the products are small; threads only add contention).
- **Task parameters.** Columns of ``X`` before the last (task parameters) are ignored by this
  model except that they delimit recordings (table contract, :mod:`asm.table`);
  ``profile(params)`` still checks their number, the rule of every sensory model
  (:mod:`asm._profile_base`).
- **hmmlearn's spellings.** ``fit(X, y, lengths=...)`` takes hmmlearn's sequence lengths
  and :meth:`HMMGMRRegressor.sample` is hmmlearn's ``sample`` of ``hmm_`` (joint samples of
  ``(s, channels)``). hmmlearn's ``n_components`` is ``n_states`` here, and not offered as a
  second name: scikit-learn's estimator checks treat an estimator with an ``n_components``
  attribute as a decomposition and set it. ``docs/migration.md`` has the whole table.
"""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Iterator
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import linalg
from sklearn.exceptions import ConvergenceWarning

from asm._checks import MAGNITUDE_MAX
from asm._loaded_state import require_array, require_bounded, require_int
from asm._profile_base import ProfileRegressorBase, restore_on_error
from asm.gmr import ScalarInputGMR
from asm.regularized_hmm import build_hmm, fit_hmm
from asm.table import check_table, recording_bounds

__all__ = ["HMMGMRRegressor", "check_hmm_hyperparameters"]

_COVARIANCE_TYPES = ("full", "diag", "tied")


#: Largest convergence threshold accepted (nats); beyond it EM stops after one iteration
#: whatever the data.
_MAX_TOL = 1e6
_MAX_SEED = 2**32 - 1
#: Smallest covariance regularisation (standardised units): below it the state covariances
#: can be numerically singular (a Cholesky factorisation fails).
_MIN_REG_COVAR = 1e-12
#: Largest number of hidden states and of Baum-Welch iterations accepted.
_MAX_STATES = 10_000
_MAX_ITER = 1_000_000


class HMMGMRRegressor(ProfileRegressorBase):
    """Hidden Markov model + Gaussian mixture regression over the progress ``s``.

    Girgin and Ugur, §II-C/D: a Gaussian HMM on the joint ``(s, wrench)`` sequences, fitted by
    Baum–Welch (one sequence per recording), reproduced by GMR with ``s`` as input
    (eqs. 7–9). See the module docstring for the initialisation, regularisation,
    convergence and weighting choices.

    Parameters
    ----------
    n_states : int, default=10
        Number of hidden states (the paper uses 10), in ``[1, 10000]``.
    covariance_type : {"full", "diag", "tied"}, default="full"
        Shape of the state covariances. With ``"diag"`` the states carry no correlation
        between ``s`` and the channels, so the GMR output is a smooth blend of state means
        without per-state slopes. (hmmlearn's ``"spherical"`` is not offered: one variance
        for progress and forces in different units has no meaning.)
    n_iter : int, default=100
        Maximum number of Baum–Welch iterations, in ``[1, 10**6]``.
    tol : float, default=1e-2
        Convergence threshold on the change of the total log-likelihood of the standardised
        data (nats), in ``[0, 1e6]``.
    reg_covar : float, default=1e-6
        Added to the diagonal of every state covariance after every M-step, in standardised
        units (each column divided by its standard deviation). Must lie in ``[1e-12, 1]``:
        more than the variance of the standardised data would swamp it, less leaves the
        covariances numerically singular.
    random_state : int, RandomState instance or None, default=None
        Passed to hmmlearn (the initialisation itself is deterministic). An integer seed
        lies in ``[0, 2**32 - 1]``.

    Attributes
    ----------
    hmm_ : hmmlearn.hmm.GaussianHMM
        The fitted HMM in original units; feature 0 is ``s``, features 1.. the channels.
        (A subclass; its ``reg_covar`` is in the standardised units used during fit.)
    weights_ : ndarray of shape (n_states,)
        GMR mixture weights: normalised expected state occupancies of the final E-step.
    gmr_ : asm.gmr.ScalarInputGMR
        The precomputed regression (what :meth:`profile` returns).
    converged_ : bool
        Whether the last log-likelihood change was below ``tol`` within ``n_iter`` iterations.
    n_iter_ : int
        Number of EM iterations performed.
    log_likelihood_history_ : ndarray of shape (n_iter_,)
        Total log-likelihood of the standardised training data before each M-step.
    n_features_in_ : int
        Number of columns of ``X`` seen in fit (task parameters + 1).
    n_params_ : int
        Number of task parameters (``n_features_in_ - 1``).
    n_outputs_ : int
        Number of channels.
    n_recordings_ : int
        Number of recordings (sequences) in the training table (``len(lengths)`` when given).
    feature_names_in_ : ndarray of str
        Column names of ``X`` (when it had them).

    Notes
    -----
    ``predict(X, return_std=True)`` returns the conditional standard deviation of the GMR
    mixture (law of total variance: within-state conditional variance plus the spread of the
    state regressions). ``profile(params)`` returns ``gmr_``: ``p(s)`` is the mean,
    ``p.std(s)``, ``p.cov(s)`` and ``p.mean_std(s)`` the uncertainty.

    References
    ----------
    .. [1] H. Girgin and E. Ugur, "Towards generalizable associative skill
           memories", §II-C and §II-D, eqs. 7-9.

    Examples
    --------
    >>> import numpy as np
    >>> from asm import HMMGMRRegressor
    >>> from asm.synthetic import make_insertion_like_library
    >>> X, y, _ = make_insertion_like_library([0.1], n_samples=60, noise=0.1, random_state=0)
    >>> model = HMMGMRRegressor(n_states=4, random_state=0).fit(X[:, 1:], y)
    >>> p = model.profile()
    >>> print(p(0.5).shape, np.round(p(1.0)[2], 1))
    (6,) -17.2
    """

    def __init__(
        self,
        n_states: int = 10,
        covariance_type: str = "full",
        n_iter: int = 100,
        tol: float = 1e-2,
        reg_covar: float = 1e-6,
        random_state: Any = None,
    ) -> None:
        self.n_states = n_states
        self.covariance_type = covariance_type
        self.n_iter = n_iter
        self.tol = tol
        self.reg_covar = reg_covar
        self.random_state = random_state

    _uses_params = False

    # ------------------------------------------------------------------ fitting
    @restore_on_error
    def fit(self, X: ArrayLike, y: ArrayLike, lengths: ArrayLike | None = None) -> HMMGMRRegressor:
        """Fit the HMM by Baum–Welch and build the GMR.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_params + 1)
            Task parameters (only used to delimit recordings), then progress ``s`` in
            ``[0, 1]`` as the last column. Rows of one recording are contiguous.
        y : array-like of shape (n_samples, n_channels) or (n_samples,)
            Channels (e.g. the wrench, N and N m).
        lengths : array-like of int, optional
            hmmlearn's sequence lengths (summing to ``n_samples``), each sequence one
            Baum–Welch sequence. Default: the recordings of the table
            (:func:`asm.table.recording_bounds`). Given lengths may split recordings further
            but no sequence may run across a recording boundary of ``X`` (a change of the
            task parameters or a step back in progress).

        Returns
        -------
        self
        """
        self._check_hyper()
        Xa, ya, bounds = self._validate_fit_table(X, y)
        seq = _sequence_lengths(lengths, bounds, Xa.shape[0])
        self._fit_sequences(Xa[:, -1], ya, seq)
        self.n_recordings_ = len(seq)
        return self

    def _check_hyper(self) -> None:
        check_hmm_hyperparameters(self)

    def _fit_sequences(
        self, s: NDArray[np.float64], y: NDArray[np.float64], lengths: NDArray[np.int_]
    ) -> None:
        """Fit on validated progress ``s`` (n,), channels ``y`` (n, c) and sequence lengths."""
        n_states = int(self.n_states)
        Z = np.column_stack([s, y])
        n = Z.shape[0]
        if n < n_states:
            raise ValueError(
                f"n_states: {n_states} states need at least {n_states} samples, got {n}"
            )
        offset = Z.mean(axis=0)
        scale = Z.std(axis=0)
        constant = scale <= 1e-12 * np.maximum(1.0, np.abs(offset))
        scale[constant] = 1.0
        if constant[0]:
            warnings.warn(
                "X[:, -1] (progress s) takes a single value; the model cannot depend on s",
                UserWarning,
                stacklevel=3,
            )
        for j in np.flatnonzero(constant[1:]):
            warnings.warn(
                f"y[:, {j}] is constant ({offset[j + 1]:.6g}); its prediction is that "
                f"constant and its std reflects only reg_covar",
                UserWarning,
                stacklevel=3,
            )
        Zs = (Z - offset) / scale
        n_distinct = np.unique(Zs, axis=0).shape[0]
        if n_distinct < n_states:
            warnings.warn(
                f"n_states={n_states} exceeds the {n_distinct} distinct samples; several "
                f"states will coincide (consider fewer states)",
                UserWarning,
                stacklevel=3,
            )

        hmm = fit_hmm(
            Zs,
            lengths,
            n_states=n_states,
            covariance_type=self.covariance_type,
            reg_covar=float(self.reg_covar),
            n_iter=int(self.n_iter),
            tol=float(self.tol),
            random_state=self.random_state,
        )
        history = np.asarray(hmm.monitor_.history, dtype=np.float64)
        occupancy = np.asarray(getattr(hmm, "occupancy_", np.ones(n_states)), dtype=np.float64)
        weights = occupancy / occupancy.sum()

        # back to original units: z = offset + scale * z_std
        covs_std = hmm.covars_
        means = hmm.means_ * scale + offset
        covs = covs_std * scale[None, :, None] * scale[None, None, :]
        for i in range(n_states):
            try:
                linalg.cholesky(covs_std[i], lower=True)
            except linalg.LinAlgError as exc:  # pragma: no cover - reg_covar prevents it
                raise ValueError(
                    f"fit: state {i} has a singular covariance; increase reg_covar"
                ) from exc
        self.hmm_ = build_hmm(hmm.startprob_, hmm.transmat_, means, covs, self.covariance_type, hmm)
        self.weights_ = weights
        self.n_iter_ = int(hmm.monitor_.iter)
        self.log_likelihood_history_ = history
        self.converged_ = bool(hmm.monitor_.converged)
        try:  # the regression must be finite on [0, 1] (ScalarInputGMR checks it)
            self.gmr_ = ScalarInputGMR(weights, means, covs, in_idx=0)
        except ValueError as exc:  # pragma: no cover - reg_covar >= 1e-12 and the data bound
            raise ValueError(f"fit: the fitted mixture is degenerate ({exc})") from exc
        if not self.converged_:
            last = f"{history[-1] - history[-2]:.3g}" if history.size >= 2 else "n/a"
            warnings.warn(
                f"HMMGMRRegressor: Baum–Welch did not converge within n_iter={self.n_iter} "
                f"iterations (last log-likelihood change {last}, tol={self.tol}); increase "
                f"n_iter or tol",
                ConvergenceWarning,
                stacklevel=3,
            )

    # ------------------------------------------------------------------ prediction
    def predict_cov(self, X: ArrayLike) -> NDArray[np.float64]:
        """Conditional covariance ``(n_samples, n_channels, n_channels)`` at the rows of X."""
        return self.gmr_.cov(self._validate_query_table(X)[:, -1])

    def _make_profile(self, h: NDArray[np.float64]) -> ScalarInputGMR:
        return self.gmr_

    def _make_spread(self, h: NDArray[np.float64]) -> Any:
        return self.gmr_.mean_std

    def sample(
        self, n_samples: int = 1, random_state: Any = None, currstate: int | None = None
    ) -> tuple[NDArray[np.float64], NDArray[np.int_]]:
        """Draw a sequence from the fitted HMM (hmmlearn's ``sample`` of ``hmm_``).

        Parameters
        ----------
        n_samples : int, default=1
            Length of the sequence.
        random_state : int, RandomState instance or None, default=None
            Seed (default: the model's ``random_state``, as hmmlearn does).
        currstate : int, optional
            State to start from (default: drawn from the start distribution).

        Returns
        -------
        Z : ndarray of shape (n_samples, 1 + n_outputs)
            Joint samples ``(s, channels)`` in the original units; ``s`` is not clipped to
            ``[0, 1]`` (a Gaussian state reaches beyond).
        state_sequence : ndarray of shape (n_samples,)
            The hidden states visited.
        """
        self._require_fitted()
        if random_state is None:
            random_state = self.random_state
        return self.hmm_.sample(n_samples, random_state=random_state, currstate=currstate)

    def log_likelihood(self, X: ArrayLike, y: ArrayLike) -> float:
        """Compute the total log-likelihood of a table under ``hmm_``.

        Original units, one sequence per recording; e.g. to compare numbers of states.
        """
        self._require_fitted()
        X_arr, y_arr = check_table(X, y, n_features=self.n_features_in_)
        lengths = [b - a for a, b in recording_bounds(X_arr)]
        return float(self.hmm_.score(np.column_stack([X_arr[:, -1], y_arr]), lengths))

    # ------------------------------------------------------------------ persistence
    def _get_state(self) -> tuple[dict[str, np.ndarray], dict]:
        arrays, meta = self._base_state()
        arrays.update(
            startprob=np.asarray(self.hmm_.startprob_),
            transmat=np.asarray(self.hmm_.transmat_),
            means=np.asarray(self.hmm_.means_),
            covars=np.asarray(self.hmm_.covars_),
            weights=self.weights_,
            log_likelihood_history=self.log_likelihood_history_,
        )
        meta.update(n_iter_=int(self.n_iter_), converged_=bool(self.converged_))
        return arrays, meta

    @classmethod
    def _from_state(cls, arrays: dict[str, np.ndarray], meta: dict) -> HMMGMRRegressor:
        """Rebuild a fitted model, validated as strictly as :meth:`fit` validates its input.

        The means are bounded by :data:`asm._checks.MAGNITUDE_MAX` (the bound on the data
        ``fit`` accepts) and the covariances by its square; the rebuilt regression must
        predict finite means, standard deviations and covariances on a grid of progress
        values (:class:`asm.gmr.ScalarInputGMR` checks it). Files of the earlier format
        (``n_features_in``, ``n_iter``, ``converged``, ``y_1d``) load too.
        """
        means = require_bounded(arrays, "means", ndim=2)
        with _malformed_metadata(cls):
            meta = {_LEGACY.get(k, k): v for k, v in meta.items()}
            est = cls._base_from_state(meta, defaults={"n_outputs_": means.shape[1] - 1})
            est._check_hyper()
        startprob = require_array(arrays, "startprob", ndim=1).astype(np.float64)
        k = startprob.shape[0]
        transmat = require_array(arrays, "transmat", ndim=2).astype(np.float64)
        covars = require_bounded(arrays, "covars", ndim=3, bound=MAGNITUDE_MAX**2)
        weights = require_array(arrays, "weights", ndim=1).astype(np.float64)
        history = require_array(arrays, "log_likelihood_history", ndim=1).astype(np.float64)
        d = means.shape[1]
        if k != est.n_states:
            raise ValueError(
                f"path: array 'startprob' holds {k} states; the hyper-parameter n_states is "
                f"{est.n_states}"
            )
        if (
            transmat.shape != (k, k)
            or means.shape[0] != k
            or covars.shape != (k, d, d)
            or weights.shape != (k,)
            or d < 2
            or est.n_outputs_ != d - 1
        ):
            raise ValueError("path: HMMGMRRegressor arrays have inconsistent shapes")
        for key, a in (("weights", weights), ("startprob", startprob), ("transmat", transmat)):
            if np.any(a < 0) or np.any(a > 1):
                raise ValueError(f"path: array {key!r} must hold probabilities in [0, 1]")
        if not np.isclose(weights.sum(), 1.0):
            raise ValueError("path: HMMGMRRegressor weights must be a distribution")
        if not isinstance(meta.get("converged_", False), bool):
            raise ValueError("path: field 'converged_' must be true or false")
        try:
            est.gmr_ = ScalarInputGMR(weights, means, covars, in_idx=0)
            est.hmm_ = build_hmm(startprob, transmat, means, covars, est.covariance_type)
        except ValueError as exc:
            raise ValueError(f"path: invalid HMMGMRRegressor state: {exc}") from exc
        est.weights_ = weights
        est.log_likelihood_history_ = history
        est.n_iter_ = require_int(meta, "n_iter_", default=history.size)
        est.converged_ = meta.get("converged_", False)
        return est


#: Keys of HMM-GMR's earlier state format -> the current ones.
_LEGACY = {"n_iter": "n_iter_", "converged": "converged_"}


# ---------------------------------------------------------------------- helpers
def check_hmm_hyperparameters(est: Any) -> None:
    """Check the HMM hyper-parameters of an estimator (HMM-GMR and interpolated GMR).

    Reads ``n_states``, ``covariance_type``, ``n_iter``, ``tol``, ``reg_covar`` and
    ``random_state`` from ``est`` (see :class:`HMMGMRRegressor` for their ranges).

    Raises
    ------
    ValueError
        Naming the first hyper-parameter out of its range.

    Examples
    --------
    >>> from asm import HMMGMRRegressor
    >>> from asm.hmm_gmr import check_hmm_hyperparameters
    >>> check_hmm_hyperparameters(HMMGMRRegressor(n_states=4))
    >>> check_hmm_hyperparameters(HMMGMRRegressor(n_states=0))
    Traceback (most recent call last):
        ...
    ValueError: n_states: expected an integer in [1, 10000], got 0
    """
    n = est.n_states
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 1 <= n <= _MAX_STATES:
        raise ValueError(f"n_states: expected an integer in [1, {_MAX_STATES}], got {n!r}")
    cov_type = est.covariance_type
    if not isinstance(cov_type, str) or cov_type not in _COVARIANCE_TYPES:
        raise ValueError(
            f"covariance_type: expected one of {_COVARIANCE_TYPES}, got {est.covariance_type!r}"
        )
    it = est.n_iter
    if isinstance(it, bool) or not isinstance(it, int | np.integer) or not 1 <= it <= _MAX_ITER:
        raise ValueError(f"n_iter: expected an integer in [1, {_MAX_ITER}], got {it!r}")
    if not is_real(est.tol) or not 0.0 <= est.tol <= _MAX_TOL:  # False for NaN
        raise ValueError(f"tol: expected a number in [0, {_MAX_TOL:g}] nats, got {est.tol!r}")
    rs = est.random_state
    if not (
        rs is None
        or isinstance(rs, np.random.RandomState)
        or (isinstance(rs, int | np.integer) and not isinstance(rs, bool) and 0 <= rs <= _MAX_SEED)
    ):
        raise ValueError(
            f"random_state: expected None, an integer seed in [0, 2**32 - 1] or a "
            f"numpy RandomState, got {rs!r}"
        )
    if not is_real(est.reg_covar) or not _MIN_REG_COVAR <= est.reg_covar <= 1.0:
        raise ValueError(
            f"reg_covar: expected a number in [{_MIN_REG_COVAR:g}, 1] (standardised units: "
            f"1 is the variance of every column), got {est.reg_covar!r}"
        )


def _sequence_lengths(
    lengths: ArrayLike | None, bounds: list[tuple[int, int]], n: int
) -> NDArray[np.int_]:
    """Return the sequence lengths (hmmlearn's ``lengths``) checked against the recordings."""
    if lengths is None:
        return np.array([b - a for a, b in bounds])
    a = np.asarray(lengths)
    if a.ndim != 1 or a.size == 0 or a.dtype.kind not in "iu" or np.any(a < 1):
        raise ValueError(f"lengths: expected positive integers (one per sequence), got {lengths!r}")
    if int(a.sum()) != n:
        raise ValueError(f"lengths: expected lengths summing to the {n} rows of X, got {a.sum()}")
    starts = set(np.cumsum(a)[:-1].tolist())
    across = [b0 for b0, _ in bounds[1:] if b0 not in starts]
    if across:
        raise ValueError(
            f"lengths: a sequence runs across a recording boundary of X at row {across[0]} "
            f"(a change of the task parameters or a step back in progress)"
        )
    return a.astype(np.int64)


def is_real(v: Any) -> bool:
    """Whether ``v`` is a real number (int or float, numpy's included; not a bool)."""
    return not isinstance(v, bool) and isinstance(v, int | float | np.integer | np.floating)


@contextlib.contextmanager
def _malformed_metadata(cls: type) -> Iterator[None]:
    """Turn a missing or mistyped entry of saved metadata into the loaders' ``ValueError``."""
    try:
        yield
    except (KeyError, TypeError) as exc:
        raise ValueError(f"path: malformed {cls.__name__} metadata: {exc}") from exc
