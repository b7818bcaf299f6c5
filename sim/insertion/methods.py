"""The reference force models of the insertion experiment, by method name.

A *method* of the experiment (Kramberger et al. 2016, §IV) is the sensory model whose
force/torque profile is the reference of the execution: ``"lwr"`` (the LWR-generalized
profile, eqs. 4-13), the nearest demonstration (the paper's baseline, with three rules for a
query halfway between two library depths), ``"gmr"`` (one HMM-GMR per library depth,
interpolated; Girgin and Ugur), ``"stored"`` (one stored profile) and ``"lwr-registered"``
(beyond the paper: the ``"lwr"`` model fitted on progress registered on the landing, placed
where the generalized motion lands, :class:`asm.registration.RegisteredRegressor`). Each is
built from its preset in the one table of the experiments' settings,
:data:`asm.registry.PRESETS` (:data:`PRESET_OF`).
"""

from __future__ import annotations

from typing import Any

from asm.registry import PRESETS

__all__ = ["METHODS", "NEAREST_TIES", "PRESET_OF", "make_method_model"]

#: method name -> its preset in :data:`asm.registry.PRESETS`
PRESET_OF = {
    "lwr": "lwr",
    "nearest": "nearest",
    "nearest_lower": "nearest:lower",
    "nearest_upper": "nearest:upper",
    "gmr": "interp-gmr",
    "stored": "stored",
    "lwr-registered": "lwr-registered",  # its base: the "lwr" method's estimator
}

#: nearest-demonstration baselines and their rule for a query halfway between two library
#: depths (every held-out depth of the protocol is): "nearest" takes the first recording in
#: the library's order, i.e. the deeper one for the 16 -> 4 cm order
#: (from the presets: ``{"nearest": "first", "nearest_lower": "lower", "nearest_upper": "upper"}``)
NEAREST_TIES = {
    m: PRESETS[PRESET_OF[m]].params["ties"] for m in ("nearest", "nearest_lower", "nearest_upper")
}

#: every reference force model an experiment can run, by name
METHODS = tuple(PRESET_OF)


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
        A scikit-learn regressor with ``profile(params)``: the method's preset
        (:data:`PRESET_OF`, :func:`asm.registry.make_preset`).

    Raises
    ------
    ValueError
        If ``name`` is not one of :data:`METHODS`.

    Examples
    --------
    >>> make_method_model("nearest_upper")
    NearestDemoRegressor(ties='upper')
    """
    if name not in PRESET_OF:
        raise ValueError(f"methods: unknown method {name!r}; expected one of {', '.join(METHODS)}")
    if name == "lwr" and sensory_model is not None:
        from sklearn.base import clone

        return clone(sensory_model)
    from asm.registry import make_preset

    if name == "lwr-registered" and sensory_model is not None:
        return make_preset(PRESET_OF[name], base=make_method_model("lwr", sensory_model))
    return make_preset(PRESET_OF[name])
