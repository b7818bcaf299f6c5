"""The reference force models of the insertion experiment, by method name.

A *method* of the experiment (Kramberger et al. 2016, §IV) is the sensory model whose
force/torque profile is the reference of the execution: ``"lwr"`` (the LWR-generalized
profile, eqs. 4-13), the nearest demonstration (the paper's baseline, with three rules for a
query halfway between two library depths), ``"gmr"`` (one HMM-GMR per library depth,
interpolated; Girgin and Ugur), ``"stored"`` (one stored profile) and ``"lwr-registered"``
(beyond the paper: the ``"lwr"`` model fitted on progress registered on the landing, placed
where the generalized motion lands, :class:`asm.registration.RegisteredRegressor`). Each is
built through the shared registry :mod:`asm.registry` with the hyper-parameters the
experiment uses.
"""

from __future__ import annotations

from typing import Any

__all__ = ["METHODS", "NEAREST_TIES", "make_method_model"]

#: nearest-demonstration baselines and their rule for a query halfway between two library
#: depths (every held-out depth of the protocol is): "nearest" takes the first recording in
#: the library's order, i.e. the deeper one for the 16 -> 4 cm order
NEAREST_TIES = {"nearest": "first", "nearest_lower": "lower", "nearest_upper": "upper"}

#: method name -> (registry name, hyper-parameters)
_SPECS: dict[str, tuple[str, dict[str, Any]]] = {
    "lwr": ("lwr", {"out_of_range": "nearest"}),
    **{m: ("nearest", {"ties": rule}) for m, rule in NEAREST_TIES.items()},
    "gmr": ("interp-gmr", {"n_states": 10, "random_state": 0, "out_of_range": "clamp"}),
    "stored": ("stored", {}),
    "lwr-registered": ("lwr-registered", {}),  # its base: the "lwr" method's estimator
}

#: every reference force model an experiment can run, by name
METHODS = tuple(_SPECS)


def make_method_model(name: str, sensory_model: Any = None) -> Any:
    """Build a fresh, unfitted estimator for a method name.

    Parameters
    ----------
    name : str
        One of :data:`METHODS`.
    sensory_model : estimator, optional
        Replaces the estimator of ``"lwr"`` (cloned, so the caller's object stays unfitted),
        also as the base of ``"lwr-registered"``.

    Returns
    -------
    estimator
        A scikit-learn regressor with ``profile(params)``.

    Raises
    ------
    ValueError
        If ``name`` is not one of :data:`METHODS`.
    """
    if name not in _SPECS:
        raise ValueError(f"methods: unknown method {name!r}; expected one of {', '.join(METHODS)}")
    if name == "lwr" and sensory_model is not None:
        from sklearn.base import clone

        return clone(sensory_model)
    from asm.registry import make_model

    registry_name, params = _SPECS[name]
    if name == "lwr-registered":
        params = {**params, "base": make_method_model("lwr", sensory_model)}
    return make_model(registry_name, **params)
