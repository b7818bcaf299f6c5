"""A skill: a movement and its sensory model at given task parameters.

Kramberger et al. 2016 generalize a *complete skill* to a new condition: the
movement (a DMP whose parameters come from eq. 6) and the force/torque profile it should feel
(eqs. 7 and 12). :class:`Skill` bundles both at fixed task parameters; it is what an
experiment executes (the controller follows :attr:`Skill.dmp` and compares the measured wrench
with :meth:`Skill.expected_wrench` at the current progress).

:meth:`Skill.refit` fits the skill again on a grown library (a library that learns from its
own successful executions, see :meth:`asm.data.DemonstrationLibrary.add`), and
:func:`wrench_std` gives the standard deviation the sensory model expects along the
movement -- the model's own for the GMR family, the library's weighted spread around the
LWR mean otherwise -- for the variance-aware gains of :class:`asm.coupling.ForceCoupling`
and :class:`asm.admittance.AdmittanceAdapter`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import clone
from sklearn.utils.validation import check_is_fitted

from asm.persistence import nest_state, unnest_state

__all__ = ["GridStd", "Skill", "wrench_std"]


def _task_params(params: Any) -> NDArray[np.float64]:
    """Return task parameters as a flat float array, or raise a TypeError naming ``params``."""
    if isinstance(params, str | bytes) or params is None:
        raise TypeError(f"params: expected task parameters (numbers), got {params!r}")
    try:
        return np.asarray(params, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError, OverflowError) as exc:
        raise TypeError(f"params: expected task parameters (numbers), got {params!r}") from exc


class Skill:
    """A movement primitive plus the wrench expected along it, at fixed task parameters.

    Parameters
    ----------
    movement : DMP, CartesianDMP or fitted MovementGeneralizer
        The movement. A generalizer is asked for the DMP at ``params``.
    sensory_model : fitted estimator with ``profile(params)``
        E.g. :class:`asm.LWRRBFRegressor`, :class:`asm.NearestDemoRegressor`,
        :class:`asm.HMMGMRRegressor`, fitted on the table ``X = [params..., s]``.
    params : array-like of shape (n_params,)
        Task parameters of the skill (e.g. ``[depth]`` in metres); empty for a model fitted
        without task parameters.

    Attributes
    ----------
    movement : DMP, CartesianDMP or MovementGeneralizer
        The movement as given (what :meth:`refit` fits again).
    dmp : DMP or CartesianDMP
        The movement to execute.
    sensory_model : estimator
        The sensory model.
    params : ndarray of shape (n_params,)
        Task parameters.

    Raises
    ------
    ValueError
        If ``params`` is not finite or does not match the sensory model, or the movement is
        not a fitted DMP / generalizer.
    sklearn.exceptions.NotFittedError
        If the sensory model is not fitted.

    Examples
    --------
    >>> import numpy as np
    >>> from asm import Skill
    >>> from asm.synthetic import make_insertion_like_demonstrations
    >>> library = make_insertion_like_demonstrations(n_samples=100)
    >>> skill = Skill.from_library(library, params=[0.09])
    >>> print(type(skill.movement).__name__, np.round(skill.expected_wrench(0.5)[2], 1))
    MovementGeneralizer -8.8
    """

    def __init__(self, movement: Any, sensory_model: Any, params: ArrayLike = ()) -> None:
        h = _task_params(params)
        if not np.all(np.isfinite(h)):
            raise ValueError("params: expected finite task parameters, got NaN or inf")
        if not hasattr(sensory_model, "profile"):
            raise ValueError(
                f"sensory_model: expected an estimator with profile(params), got "
                f"{type(sensory_model).__name__}"
            )
        check_is_fitted(sensory_model)
        if hasattr(movement, "generalize"):
            dmp = movement.generalize(h)
        elif hasattr(movement, "rollout") and hasattr(movement, "to_vector"):
            check_is_fitted(movement, "weights_")
            dmp = movement
        else:
            raise ValueError(
                f"movement: expected a fitted DMP, CartesianDMP or MovementGeneralizer, got "
                f"{type(movement).__name__}"
            )
        self.movement = movement
        self.dmp = dmp
        self.sensory_model = sensory_model
        self.params = h
        self._profile = sensory_model.profile(h)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_library(
        cls,
        library: Any,
        params: ArrayLike,
        sensory_model: Any = None,
        movement: Any = None,
    ) -> Skill:
        """Fit movement generalization and a sensory model on a library, then build the skill.

        Parameters
        ----------
        library : DemonstrationLibrary
            Recordings with motion, wrench and task parameters.
        params : array-like of shape (n_params,)
            Task parameters of the new skill (columns in ``library.param_names``).
        sensory_model : estimator, optional
            Unfitted sensory model (cloned, then fitted on ``library.to_table()``); default
            :class:`asm.LWRRBFRegressor` on the DMP's phase (its ``alpha_x`` and ``overlap``).
        movement : MovementGeneralizer, optional
            Unfitted generalizer (cloned, then fitted on the library); default
            ``MovementGeneralizer()``.

        Returns
        -------
        Skill
        """
        from asm.generalization import MovementGeneralizer
        from asm.lwr_rbf import LWRRBFRegressor

        gen = clone(movement) if movement is not None else MovementGeneralizer()
        gen.fit(library)
        if sensory_model is None:
            # the wrench RBFs live on the movement DMP's phase
            # (Kramberger et al. 2016, §III-B, after eq. 5)
            shared = {
                k: getattr(gen.dmps_[0], k)
                for k in ("alpha_x", "overlap")
                if getattr(gen.dmps_[0], k, None) is not None
            }
            model = LWRRBFRegressor(**shared)
        else:
            model = clone(sensory_model)
        X, y, _ = library.to_table()
        model.fit(X, y)
        return cls(gen, model, params)

    def refit(self, library: Any, sensory_model: Any = None, movement: Any = None) -> Skill:
        """Fit the movement and the sensory model again on a library; return a new skill.

        The skill itself is not changed (a new one is returned at the same parameters).

        Parameters
        ----------
        library : DemonstrationLibrary
            E.g. the skill's library grown by :meth:`DemonstrationLibrary.add`; its task
            parameters must match :attr:`params` in number.
        sensory_model : estimator, optional
            Unfitted template (cloned); default: a clone of :attr:`sensory_model` (its
            hyper-parameters, refitted from scratch).
        movement : MovementGeneralizer, optional
            Template (cloned); default: a clone of :attr:`movement` when it is a
            generalizer. A skill made from a single DMP keeps that DMP (nothing to fit).

        Returns
        -------
        Skill

        Raises
        ------
        ValueError
            If ``library`` is not a library of recordings with a wrench, or its task
            parameters do not match the skill's.
        """
        if not hasattr(library, "to_table") or not hasattr(library, "param_names"):
            raise ValueError(
                f"library: expected a DemonstrationLibrary, got {type(library).__name__}"
            )
        if len(library.param_names) != self.params.size:
            raise ValueError(
                f"library: has task parameters {list(library.param_names)}, the skill "
                f"{self.params.size} ({self.params.tolist()})"
            )
        source = movement if movement is not None else self.movement
        gen = clone(source).fit(library) if hasattr(source, "generalize") else self.dmp
        model = clone(sensory_model if sensory_model is not None else self.sensory_model)
        X, y, _ = library.to_table()
        model.fit(X, y)
        return type(self)(gen, model, self.params)

    # ------------------------------------------------------------------ queries
    def expected_wrench(self, s: Any) -> NDArray[np.float64]:
        """Return the expected wrench at progress ``s`` (fast path, no validation of ``s``).

        Parameters
        ----------
        s : float or ndarray of shape (m,)
            Progress ``t / tau`` in ``[0, 1]`` (for a DMP: ``-ln(x) / alpha_x``).

        Returns
        -------
        ndarray of shape (n_channels,) or (m, n_channels)
            Units of the model's training ``y`` (N, N m).
        """
        return self._profile(s)

    def expected_std(self, library: Any = None, n_grid: int = 201) -> Any:
        """Return ``sigma(s)``, the predicted standard deviation along the skill.

        See :func:`wrench_std` (``library`` is needed for a model without its own
        uncertainty, e.g. LWR-RBF).
        """
        return wrench_std(self.sensory_model, self.params, library=library, n_grid=n_grid)

    @property
    def profile(self) -> Any:
        """The sensory model's ``profile(params)`` callable at the skill's parameters."""
        return self._profile

    def __repr__(self) -> str:
        """Return a short description: the DMP and model types and the parameters."""
        return (
            f"Skill(dmp={type(self.dmp).__name__}, sensory_model="
            f"{type(self.sensory_model).__name__}, params={self.params.tolist()})"
        )

    # ------------------------------------------------------------------ persistence
    def __getstate__(self) -> dict[str, Any]:
        """Return the pickled state (without the profile closure)."""
        # the profile is a closure (not picklable); it is rebuilt on unpickling (joblib)
        state = self.__dict__.copy()
        state.pop("_profile", None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Restore the pickled state and rebuild the profile."""
        self.__dict__.update(state)
        self._profile = self.sensory_model.profile(self.params)

    def _get_state(self) -> tuple[dict[str, np.ndarray], dict]:
        for what, obj in (("dmp", self.dmp), ("sensory_model", self.sensory_model)):
            if not hasattr(obj, "_get_state"):
                raise ValueError(f"obj: the skill's {what} ({type(obj).__name__}) cannot be saved")
        d_arrays, d_meta = self.dmp._get_state()
        m_arrays, m_meta = self.sensory_model._get_state()
        arrays = {**nest_state("dmp", d_arrays), **nest_state("model", m_arrays)}
        arrays["params"] = self.params
        meta = {
            "dmp": {
                "module": type(self.dmp).__module__,
                "class": type(self.dmp).__qualname__,
                "state": d_meta,
            },
            "model": {
                "module": type(self.sensory_model).__module__,
                "class": type(self.sensory_model).__qualname__,
                "state": m_meta,
            },
        }
        return arrays, meta

    @classmethod
    def _from_state(cls, arrays: dict[str, np.ndarray], meta: dict) -> Skill:
        from asm.persistence import _resolve_class, require_array

        parts = {}
        for key, prefix in (("dmp", "dmp"), ("model", "model")):
            m = meta.get(key) if isinstance(meta, dict) else None
            if not isinstance(m, dict):
                raise ValueError(f"path: Skill state lacks its {key}")
            klass = _resolve_class(m.get("module"), m.get("class"))
            parts[key] = klass._from_state(unnest_state(prefix, arrays), m.get("state", {}))
        params = require_array(arrays, "params", ndim=1).astype(np.float64)
        return cls(parts["dmp"], parts["model"], params)


class GridStd:
    """``sigma(s)``: a standard deviation tabulated on a uniform progress grid, interpolated.

    Parameters
    ----------
    values : ndarray of shape (n_grid, n_channels)
        Standard deviations (units of the wrench) at ``s = linspace(0, 1, n_grid)``.

    Notes
    -----
    ``sigma(s)`` for a scalar ``s`` in ``[0, 1]`` returns shape ``(n_channels,)`` (linear
    interpolation, the control-loop fast path); for an array of shape ``(m,)`` it returns
    ``(m, n_channels)``. Progress outside ``[0, 1]`` raises a ``ValueError`` naming ``s``.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.skill import GridStd
    >>> sigma = GridStd(np.array([[1.0, 2.0], [3.0, 4.0]]))
    >>> print(sigma(0.5), sigma(np.array([0.0, 1.0])).shape)
    [2. 3.] (2, 2)
    """

    def __init__(self, values: NDArray[np.float64]) -> None:
        self.values = values

    def __call__(self, s: Any) -> NDArray[np.float64]:
        """Interpolated standard deviation at progress ``s``."""
        v = self.values
        n = v.shape[0] - 1
        if np.ndim(s) == 0:
            if not 0.0 <= s <= 1.0:
                raise ValueError(f"s: expected progress in [0, 1] (finite), got {s!r}")
            x = float(s) * n
            i = min(int(x), n - 1)
            f = x - i
            return v[i] + f * (v[i + 1] - v[i])
        a = np.asarray(s, dtype=np.float64)
        if a.size and not (a.min() >= 0.0 and a.max() <= 1.0):
            raise ValueError("s: expected progress in [0, 1] (finite)")
        grid = np.linspace(0.0, 1.0, n + 1)
        return np.column_stack([np.interp(a, grid, v[:, c]) for c in range(v.shape[1])])


def wrench_std(model: Any, params: ArrayLike = (), library: Any = None, n_grid: int = 201) -> Any:
    """Return ``sigma(s)``, the standard deviation a sensory model expects at each progress.

    Parameters
    ----------
    model : fitted sensory model
        A GMR-family model (its ``profile(params)`` has ``.std(s)``: the predicted
        conditional standard deviation, used as is), or an LWR-RBF model (attributes
        ``bandwidth_``), whose spread is estimated from ``library``.
    params : array-like of shape (n_params,)
        Task parameters of the query.
    library : DemonstrationLibrary, optional
        The recordings the model was fitted on; required for a model without ``.std``.
    n_grid : int, default=201
        Progress grid of the library estimate (at least 2).

    Returns
    -------
    callable
        ``sigma(s)`` -> ndarray of shape ``(n_channels,)`` (N, N·m) for a scalar ``s``.

    Raises
    ------
    ValueError
        If the model has no ``.std`` and no library is given, or ``n_grid`` < 2.

    Notes
    -----
    The library estimate is the per-phase weighted variance of the recordings around the
    LWR mean ``mu(s)`` at the query ``h``, with the tricube weights of the model's kernel
    (Kramberger et al. 2016, eq. 13):

    ``sigma_c(s)^2 = sum_i w_i (y_ic(s) - mu_c(s))^2 / sum_i w_i``,
    ``w_i = (1 - d_i^3)^3`` for ``d_i = ||(h_i - h) / bandwidth_|| < 1`` (else 0; the
    nearest recordings get weight 1 when every ``w_i`` is 0), ``y_i(s)`` recording ``i``
    linearly interpolated at ``s``. It is the spread of the neighbouring demonstrations
    around the generalized profile: noise between demonstrations and the part of the
    depth-dependence that the local model does not explain. Tabulated on ``n_grid``
    progress values and interpolated (:class:`GridStd`).

    Examples
    --------
    >>> from asm import LWRRBFRegressor
    >>> from asm.skill import wrench_std
    >>> from asm.synthetic import make_insertion_like_demonstrations
    >>> library = make_insertion_like_demonstrations(n_samples=100, noise=0.5, random_state=0)
    >>> model = LWRRBFRegressor(n_basis=15).fit(*library.to_table()[:2])
    >>> sigma = wrench_std(model, [0.09], library=library)
    >>> print(sigma(0.5).shape, bool((sigma(0.5) > 0).all()))
    (6,) True
    """
    h = _task_params(params)
    prof = model.profile(h if model.n_params_ else None)
    if hasattr(prof, "std"):
        return prof.std
    if library is None:
        raise ValueError(
            f"library: required to estimate the spread of a {type(model).__name__} (its "
            f"profile has no std)"
        )
    if int(n_grid) != n_grid or n_grid < 2:
        raise ValueError(f"n_grid: expected an integer >= 2, got {n_grid!r}")
    grid = np.linspace(0.0, 1.0, int(n_grid))
    mu = np.asarray(prof(grid))
    P = library.params_array()
    bw = np.asarray(getattr(model, "bandwidth_", np.full(P.shape[1], np.inf)), dtype=float)
    d = np.sqrt(np.sum(((P - h) / bw) ** 2, axis=1)) if P.shape[1] else np.zeros(len(library))
    w = np.where(d < 1.0, (1.0 - np.minimum(d, 1.0) ** 3) ** 3, 0.0)
    if not w.sum() > 0:
        w = (d == d.min()).astype(float)
    var = np.zeros_like(mu)
    for wi, demo in zip(w, library, strict=True):
        if wi == 0:
            continue
        y = np.asarray(demo.wrench, dtype=np.float64)
        s_i = np.asarray(demo.progress, dtype=np.float64)
        yi = np.column_stack([np.interp(grid, s_i, y[:, c]) for c in range(y.shape[1])])
        var += wi * (yi - mu) ** 2
    return GridStd(np.sqrt(var / w.sum()))
