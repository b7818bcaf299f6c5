"""The sensory models by name: one registry for the command line, the experiments and notebooks.

Every sensory model has one canonical name (:data:`MODELS`); a few other spellings are
accepted and resolved to it (:data:`ALIASES`, plus case and ``_``/``-`` folding), so
``"gmr"``, ``"interp_gmr"`` and ``"interp-gmr"`` all build an
:class:`asm.interpolated_gmr.InterpolatedGMRRegressor`.

>>> from asm.registry import make_model
>>> make_model("interp-gmr", n_states=6)
InterpolatedGMRRegressor(n_states=6)

A model is built with the class's own defaults; hyper-parameters are checked against the
class's ``get_params`` before anything is built, so a misspelt one is an error that lists the
valid ones. The classes are imported only when a model is built (``import asm.registry``
stays cheap).
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = ["ALIASES", "MODELS", "canonical_name", "make_model", "model_class", "model_names"]

#: canonical name -> (module, class) of each sensory model.
MODELS: dict[str, tuple[str, str]] = {
    "lwr": ("asm.lwr_rbf", "LWRRBFRegressor"),
    "nearest": ("asm.baselines", "NearestDemoRegressor"),
    "stored": ("asm.baselines", "StoredProfileRegressor"),
    "hmm-gmr": ("asm.hmm_gmr", "HMMGMRRegressor"),
    "interp-gmr": ("asm.interpolated_gmr", "InterpolatedGMRRegressor"),
    "lwr-registered": ("asm.registration", "RegisteredRegressor"),  # LWR on landing-registered s
}

#: other accepted spellings (after folding case and ``_`` to ``-``) -> canonical name.
ALIASES: dict[str, str] = {
    "lwr-rbf": "lwr",
    "nearest-demo": "nearest",
    "stored-profile": "stored",
    "hmm": "hmm-gmr",
    "gmr": "interp-gmr",
    "interpolated-gmr": "interp-gmr",
}


def model_names(*, aliases: bool = False) -> list[str]:
    """List the canonical model names (and, with ``aliases=True``, the aliases too).

    Parameters
    ----------
    aliases : bool, default=False
        Also list the aliases (after the canonical names).

    Returns
    -------
    list of str
    """
    names = list(MODELS)
    return names + list(ALIASES) if aliases else names


def canonical_name(name: str) -> str:
    """Resolve any accepted spelling of a model to its canonical name.

    Parameters
    ----------
    name : str
        A canonical name or an alias; case and ``_`` / ``-`` are folded
        (``"Interp_GMR"`` -> ``"interp-gmr"``).

    Returns
    -------
    str
        A key of :data:`MODELS`.

    Raises
    ------
    ValueError
        If ``name`` is not a string or names no model; the message lists the valid names.
    """
    if not isinstance(name, str):
        raise ValueError(f"name: expected a model name (str), got {type(name).__name__}")
    key = name.strip().lower().replace("_", "-")
    key = ALIASES.get(key, key)
    if key not in MODELS:
        alias_text = ", ".join(f"{a} -> {c}" for a, c in ALIASES.items())
        raise ValueError(
            f"name: unknown model {name!r}; choose from {', '.join(MODELS)} (aliases: {alias_text})"
        )
    return key


def model_class(name: str) -> type:
    """Return the estimator class of a model name (any accepted spelling)."""
    module, cls = MODELS[canonical_name(name)]
    return getattr(importlib.import_module(module), cls)


def make_model(name: str, **params: Any) -> Any:
    """Build a new, unfitted sensory model by name.

    Parameters
    ----------
    name : str
        Model name (see :func:`model_names`; aliases accepted, see :func:`canonical_name`).
    **params
        Hyper-parameters of the model's class; every key must be one of its ``get_params``
        names. The values are checked by the estimator's ``fit``, as for any estimator.

    Returns
    -------
    estimator
        An unfitted scikit-learn regressor with ``profile(params)``.

    Raises
    ------
    ValueError
        If ``name`` names no model, or a key of ``params`` is not a hyper-parameter of the
        model (the message names the model and lists its hyper-parameters).
    """
    canonical = canonical_name(name)
    cls = model_class(canonical)
    valid = cls().get_params(deep=False)
    unknown = [k for k in params if k not in valid]
    if unknown:
        raise ValueError(
            f"params: {canonical} ({cls.__name__}) has no hyper-parameter(s) "
            f"{', '.join(map(repr, unknown))}; its hyper-parameters are {', '.join(valid)}"
        )
    return cls(**params)
