"""Movement generalization: DMP parameters for a new task condition (Kramberger et al. 2016, eq. 6).

Kramberger et al. 2016 generalize the movement of a skill with the function
``G_p: h -> [w^T, tau, g^T]^T`` of eq. 6, built as in Ude et al. (2010): locally weighted
regression over the library's DMP parameter vectors with the tricube kernel of eq. 13. Each
entry of the vector is regressed separately, which with a shared kernel is one set of
equivalent-kernel weights ``l_i(h)`` applied to all of them (:func:`asm.kernels.lwr_weights`).
Generalization does not preserve the quaternion norm, so the goal (and start) orientations are
renormalised afterwards; before regressing, every library quaternion is put into the
hemisphere of the first recording's (``q`` and ``-q`` are the same orientation, but their
average is not).

The start of the movement, which the paper's vector does not include, is generalized with
the same weights, so :meth:`MovementGeneralizer.generalize` returns a ready-to-run DMP.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator, clone
from sklearn.utils.validation import check_is_fitted

from asm._checks import WEIGHT_MAX, check_magnitude, check_radius
from asm._loaded_state import estimator_from_meta, json_params, object_from_state, object_state
from asm._profile_base import check_task_params, query_params, restore_on_error
from asm.dmp._validation import VALUE_MAX
from asm.kernels import OUT_OF_RANGE_MODES, lwr_weights, resolve_bandwidth
from asm.persistence import (
    nest_state,
    require_array,
    require_bounded,
    resolve_class,
    unnest_state,
)
from asm.quaternion import check_unit

__all__ = ["MovementGeneralizer"]


def _is_library(obj: Any) -> bool:
    return hasattr(obj, "params_array") and hasattr(obj, "demos") and hasattr(obj, "kind")


class MovementGeneralizer(BaseEstimator):
    """Locally weighted regression of DMP parameter vectors over task parameters (eq. 6).

    Parameters
    ----------
    bandwidth : "auto", float or array-like of shape (n_params,), default="auto"
        Radius of the tricube kernel in the units of each task parameter (e.g. metres);
        ``"auto"``: 1.5 times the widest gap between neighbouring distinct values (see
        :func:`asm.kernels.auto_bandwidth`).
    degree : {0, 1}, default=1
        Locally linear (1, as Ude et al. 2010) or locally constant (0) regression.
    out_of_range : {"raise", "nearest"}, default="raise"
        A query outside every kernel: ``ValueError``, or the nearest recording's DMP.
    dmp : DMP or CartesianDMP, optional
        Unfitted template used when fitting from a library (cloned per recording). Default:
        ``asm.CartesianDMP()`` for a Cartesian library, ``asm.DMP()`` for a joint-space one.

    Attributes
    ----------
    supports_ : ndarray of shape (n_recordings, n_params)
        Task parameters of the library.
    vectors_ : ndarray of shape (n_recordings, vector_size)
        ``[weights.ravel(), tau, goal]`` of each DMP (quaternions sign-aligned).
    starts_ : ndarray of shape (n_recordings, pose_size)
        Start of each DMP (quaternions sign-aligned).
    bandwidth_ : ndarray of shape (n_params,)
        Kernel radius per parameter (``inf``: a parameter with a single value).
    dmps_ : list of DMP
        The library's fitted DMPs (the first is the template of the generalized ones).
    cartesian_ : bool
        Whether the DMPs are Cartesian (pose ``[x, y, z, qw, qx, qy, qz]``).
    n_params_ : int

    References
    ----------
    .. [1] A. Kramberger, A. Gams, B. Nemec, C. Schou, D. Chrysostomou, O. Madsen and A. Ude,
           "Transfer of contact skills to new environmental conditions", IEEE-RAS Humanoids 2016,
           pp. 668-675, §III-B, eq. 6.

    Examples
    --------
    >>> import numpy as np
    >>> from asm import MovementGeneralizer
    >>> from asm.synthetic import make_insertion_like_demonstrations
    >>> library = make_insertion_like_demonstrations([0.04, 0.08, 0.12], n_samples=100)
    >>> gen = MovementGeneralizer().fit(library)
    >>> dmp = gen.generalize([0.1])
    >>> print(type(dmp).__name__, np.round(gen.kernel_weights([0.1]), 3))
    CartesianDMP [0.  0.5 0.5]
    """

    def __init__(
        self,
        bandwidth: Any = "auto",
        degree: int = 1,
        out_of_range: str = "raise",
        dmp: Any = None,
    ) -> None:
        self.bandwidth = bandwidth
        self.degree = degree
        self.out_of_range = out_of_range
        self.dmp = dmp

    # ------------------------------------------------------------------ fit
    @restore_on_error
    def fit(self, dmps: Any, params: ArrayLike | None = None) -> MovementGeneralizer:
        """Store the library's DMP parameter vectors.

        Parameters
        ----------
        dmps : sequence of fitted DMP / CartesianDMP, or DemonstrationLibrary
            Fitted movement primitives of one class and hyper-parameters, or a library of
            recordings (joint or Cartesian), whose DMPs are fitted here (``self.dmp``).
        params : array-like of shape (n_recordings, n_params) or (n_recordings,), optional
            Task parameters of each DMP (e.g. depths in metres). Required with DMPs; taken
            from the library (``params_array()``) otherwise.

        Returns
        -------
        self
        """
        self._check_hyper()
        if _is_library(dmps):
            if params is not None:
                raise ValueError("params: taken from the library; do not pass them as well")
            fitted = self._fit_library(dmps)
            P = np.asarray(dmps.params_array(), dtype=np.float64)
        else:
            if params is None:
                raise ValueError("params: the task parameters of each DMP are required")
            if isinstance(dmps, str | bytes) or not isinstance(dmps, Sequence):
                raise ValueError(
                    f"dmps: expected a sequence of fitted DMPs or a DemonstrationLibrary, got "
                    f"{type(dmps).__name__}"
                )
            fitted = list(dmps)
            P = query_params(params).reshape(np.shape(params))
        if len(fitted) == 0:
            raise ValueError("dmps: expected at least one DMP, got none")
        if P.ndim == 1:
            P = P[:, None]
        if P.ndim != 2 or P.shape[0] != len(fitted):
            raise ValueError(
                f"params: expected shape ({len(fitted)}, n_params), one row per DMP, got "
                f"{np.shape(params) if params is not None else P.shape}"
            )
        if not np.all(np.isfinite(P)):
            raise ValueError("params: expected finite task parameters, got NaN or inf")
        check_magnitude(P, "params")
        first = fitted[0]
        for i, d in enumerate(fitted):
            if not (hasattr(d, "to_vector") and hasattr(d, "from_vector")):
                raise ValueError(f"dmps[{i}]: expected a DMP or CartesianDMP, got {type(d)!r}")
            try:
                check_is_fitted(d, "weights_")
            except Exception as exc:
                raise ValueError(f"dmps[{i}]: the DMP is not fitted") from exc
            if type(d) is not type(first) or d.get_params() != first.get_params():
                raise ValueError(
                    f"dmps[{i}]: all DMPs must be of one class with the same hyper-parameters "
                    f"(got {type(d).__name__} {d.get_params()} vs {type(first).__name__} "
                    f"{first.get_params()})"
                )
            if d.vector_size_ != first.vector_size_ or d.start_.shape != first.start_.shape:
                raise ValueError(
                    f"dmps[{i}]: parameter vector of size {d.vector_size_}, expected "
                    f"{first.vector_size_} (same number of dimensions)"
                )
        V = np.array([d.to_vector() for d in fitted], dtype=np.float64)
        S = np.array([d.start_ for d in fitted], dtype=np.float64)
        if not (np.all(np.isfinite(V)) and np.all(np.isfinite(S))):
            raise ValueError("dmps: a DMP holds NaN or inf parameters")
        # the bounds a loaded generalizer is held to (asm.dmp._persistence)
        check_magnitude(V, "dmps: the DMP parameter vectors", bound=WEIGHT_MAX)
        check_magnitude(V[:, first.weights_.size + 1 :], "dmps: the DMP goals", bound=VALUE_MAX)
        check_magnitude(S, "dmps: the DMP starts", bound=VALUE_MAX)
        cartesian = S.shape[1] == 7 and first.weights_.shape[1] == 6
        if cartesian:
            ref = V[0, -4:]
            V[:, -4:] *= np.where(V[:, -4:] @ ref < 0, -1.0, 1.0)[:, None]
            S[:, 3:] *= np.where(S[:, 3:] @ S[0, 3:] < 0, -1.0, 1.0)[:, None]
        self.bandwidth_ = check_radius(resolve_bandwidth(self.bandwidth, P))
        self.supports_ = P
        self.vectors_ = V
        self.starts_ = S
        self.dmps_ = fitted
        self.cartesian_ = bool(cartesian)
        self.n_params_ = P.shape[1]
        return self

    def _check_hyper(self) -> None:
        """Check ``degree`` and ``out_of_range`` (``bandwidth`` is checked with the data)."""
        if (
            not isinstance(self.degree, int | np.integer)
            or isinstance(self.degree, bool)
            or self.degree not in (0, 1)
        ):
            raise ValueError(f"degree: expected 0 or 1, got {self.degree!r}")
        if not isinstance(self.out_of_range, str) or self.out_of_range not in OUT_OF_RANGE_MODES:
            raise ValueError(
                f"out_of_range: expected one of {OUT_OF_RANGE_MODES}, got {self.out_of_range!r}"
            )
        if self.dmp is not None and not (
            hasattr(self.dmp, "fit") and hasattr(self.dmp, "from_vector")
        ):
            raise TypeError(
                f"dmp: expected None or an unfitted DMP / CartesianDMP template, got "
                f"{type(self.dmp).__name__}"
            )

    def _fit_library(self, library: Any) -> list[Any]:
        asm_dmp = importlib.import_module("asm.dmp")
        if self.dmp is not None:
            template = self.dmp
        elif library.kind == "cartesian":
            template = asm_dmp.CartesianDMP()
        else:
            template = asm_dmp.DMP()
        out = []
        for i, demo in enumerate(library.demos):
            try:
                out.append(clone(template).fit(demo.t, demo.motion))
            except ValueError as exc:
                raise ValueError(f"dmps: fitting the DMP of recording {i} failed: {exc}") from exc
        return out

    # ------------------------------------------------------------------ queries
    def _check_query(self, params: ArrayLike) -> NDArray[np.float64]:
        check_is_fitted(self)
        return check_task_params(params, self.n_params_)

    def kernel_weights(self, params: ArrayLike) -> NDArray[np.float64]:
        """Equivalent-kernel weights of the library's DMPs at a query, shape (n_recordings,)."""
        h = self._check_query(params)
        return lwr_weights(
            h, self.supports_, self.bandwidth_, degree=self.degree, out_of_range=self.out_of_range
        )

    def predict_vector(self, params: ArrayLike) -> NDArray[np.float64]:
        """Generalized parameter vector ``[weights.ravel(), tau, goal]`` (eq. 6).

        Parameters
        ----------
        params : array-like of shape (n_params,)
            Query task parameters (units of the training data).

        Returns
        -------
        ndarray of shape (vector_size,)
            For Cartesian DMPs the goal quaternion (last 4 entries) is renormalised.

        Raises
        ------
        ValueError
            If the query is invalid, outside every kernel (``out_of_range="raise"``), or the
            regression gives a non-positive duration ``tau`` (extrapolation too far).
        """
        return self._generalized(params)[1]

    def _generalized(self, params: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return the kernel weights and the generalized vector (see :meth:`predict_vector`)."""
        lw = self.kernel_weights(params)
        v = lw @ self.vectors_
        nw = self.dmps_[0].weights_.size
        if not v[nw] > 0:
            raise ValueError(
                f"params: the generalized duration tau = {v[nw]:.4g} s is not positive "
                f"(extrapolating too far from the library)"
            )
        if self.cartesian_:
            v[-4:] = _unit(v[-4:], "goal")
        return lw, v

    def generalize(self, params: ArrayLike) -> Any:
        """Build a ready-to-run DMP for the query (weights, tau, goal and start generalized).

        Parameters
        ----------
        params : array-like of shape (n_params,)
            Query task parameters.

        Returns
        -------
        DMP or CartesianDMP
            A new fitted primitive of the library's class and hyper-parameters.
        """
        lw, v = self._generalized(params)
        start = lw @ self.starts_
        if self.cartesian_:
            start[3:] = _unit(start[3:], "start")
        new = self.dmps_[0].from_vector(v)
        new.start_ = start
        return new

    # ------------------------------------------------------------------ persistence
    def _get_state(self) -> tuple[dict[str, np.ndarray], dict]:
        check_is_fitted(self)
        arrays: dict[str, np.ndarray] = {
            "supports_": self.supports_,
            "vectors_": self.vectors_,
            "starts_": self.starts_,
            "bandwidth_finite": np.where(np.isinf(self.bandwidth_), 1.0, self.bandwidth_),
            "bandwidth_isinf": np.isinf(self.bandwidth_),
        }
        t_arrays, t_meta = object_state(self.dmps_[0])
        arrays.update(nest_state("template", t_arrays))
        meta = {
            # the template DMP (hyper-parameter dmp) is stored as the state's "template"
            "params": json_params(self, skip=("dmp",)),
            "template": {
                "module": type(self.dmps_[0]).__module__,
                "class": type(self.dmps_[0]).__qualname__,
                "state": t_meta,
            },
        }
        return arrays, meta

    @classmethod
    def _from_state(cls, arrays: dict[str, np.ndarray], meta: dict) -> MovementGeneralizer:
        obj = estimator_from_meta(cls, meta)
        obj._check_hyper()
        tm = meta.get("template")
        if not isinstance(tm, dict):
            raise ValueError("path: MovementGeneralizer state lacks its template DMP")
        tcls = resolve_class(tm.get("module"), tm.get("class"))
        template = object_from_state(tcls, unnest_state("template", arrays), tm.get("state", {}))
        P = require_bounded(arrays, "supports_", ndim=2)
        V = require_bounded(arrays, "vectors_", ndim=2, bound=WEIGHT_MAX)
        S = require_bounded(arrays, "starts_", ndim=2, bound=VALUE_MAX)
        bw = require_array(arrays, "bandwidth_finite", ndim=1).astype(np.float64)
        isinf = require_array(arrays, "bandwidth_isinf", ndim=1).astype(bool)
        n = P.shape[0]
        if n < 1 or V.shape != (n, template.vector_size_) or S.shape != (n, template.start_.size):
            raise ValueError("path: MovementGeneralizer arrays have inconsistent shapes")
        if bw.shape != (P.shape[1],) or isinf.shape != bw.shape or np.any(bw <= 0):
            raise ValueError("path: MovementGeneralizer bandwidth is invalid")
        nw = template.weights_.size
        check_magnitude(V[:, nw + 1 :], "path: array 'vectors_' (goals)", bound=VALUE_MAX)
        obj.supports_, obj.vectors_, obj.starts_ = P, V, S
        obj.bandwidth_ = np.where(isinf, np.inf, bw)
        if not np.array_equal(obj.bandwidth_, resolve_bandwidth(obj.bandwidth, P)):
            raise ValueError(
                "path: array 'bandwidth_finite' is not the kernel radius fit computes from "
                "'supports_' and the bandwidth hyper-parameter"
            )
        obj.cartesian_ = bool(S.shape[1] == 7 and template.weights_.shape[1] == 6)
        if obj.cartesian_:  # fit stores the DMPs' unit quaternions (sign-aligned)
            check_unit(V[:, -4:], "path: array 'vectors_' (goal quaternions)")
            check_unit(S[:, 3:], "path: array 'starts_' (start quaternions)")
        obj.n_params_ = P.shape[1]
        # the library's own DMPs are rebuilt from their vectors (same basis as the template)
        dmps = []
        for i in range(n):
            d = template.from_vector(V[i])
            d.start_ = S[i].copy()
            dmps.append(d)
        obj.dmps_ = dmps
        return obj


def _unit(q: NDArray[np.float64], what: str) -> NDArray[np.float64]:
    n = math.sqrt(float(q @ q))
    if not n > 1e-9:
        raise ValueError(
            f"params: the generalized {what} quaternion has (near) zero norm; the library's "
            f"orientations are too different to average at this query"
        )
    return q / n
