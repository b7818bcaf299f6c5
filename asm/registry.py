"""The sensory models by name: one registry for the command line, the experiments and notebooks.

Every sensory model has one canonical name (:data:`MODELS`); a few other spellings are
accepted and resolved to it (:data:`ALIASES`, plus case and ``_``/``-`` folding), so
``"gmr"``, ``"interp_gmr"`` and ``"interp-gmr"`` all build an
:class:`asm.interpolated_gmr.InterpolatedGMRRegressor`.

:func:`make_model` builds a model with the class's own defaults; hyper-parameters are
checked against the class's ``get_params`` before anything is built, so a misspelt one is an
error that lists the valid ones. The classes are imported only when a model is built
(``import asm.registry`` stays cheap).

:data:`PRESETS` is the one table of the settings the experiments of ``sim`` build their
models with (:func:`make_preset`): one preset per model, named as the model (queries outside
the library answered, the mixtures seeded with Girgin and Ugur's 10 states), and named
variants ``"<model>:<variant>"`` where an experiment deliberately differs. A model added to
:data:`MODELS` (one line) is in ``asm cv --model`` and the notebooks, and can be named in
both experiments' closed-loop model selections (their ``models=``; the defaults there are
fixed lists); without a preset of its own :func:`make_preset` builds it with its class
defaults. The insertion experiment's reference force models are the methods
listed in :mod:`sim.insertion.methods`, each one of these presets.

Examples
--------
>>> from asm.registry import ALIASES, MODELS, PRESETS, make_model, make_preset
>>> MODELS["lwr"]
('asm.lwr_rbf', 'LWRRBFRegressor')
>>> ALIASES["gmr"]
'interp-gmr'
>>> make_model("interp-gmr", n_states=6)
InterpolatedGMRRegressor(n_states=6)
>>> PRESETS["lwr"]
Preset(model='lwr', params=mappingproxy({'out_of_range': 'nearest'}))
>>> make_preset("lwr")
LWRRBFRegressor(out_of_range='nearest')
>>> make_preset("gmr", n_states=4)  # an alias, and an override of the preset
InterpolatedGMRRegressor(n_states=4, out_of_range='clamp', random_state=0)
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

__all__ = [
    "ALIASES",
    "MODELS",
    "PRESETS",
    "Preset",
    "canonical_name",
    "make_model",
    "make_preset",
    "model_class",
    "model_names",
    "preset_names",
]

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


@dataclass(frozen=True)
class Preset:
    """A named configuration of a sensory model: its registry name and hyper-parameters.

    Parameters
    ----------
    model : str
        Canonical name of the model (a key of :data:`MODELS`).
    params : mapping of str to Any, default={}
        Hyper-parameters passed to the model's class; a value that is itself a
        :class:`Preset` is built (e.g. the ``base`` of ``"lwr-registered"``).

    Examples
    --------
    >>> Preset("nearest", {"ties": "lower"}).build()
    NearestDemoRegressor(ties='lower')
    """

    model: str
    params: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        """Keep a read-only copy of ``params`` (the table is shared by every caller)."""
        object.__setattr__(self, "params", MappingProxyType(dict(self.params)))

    def build(self, **overrides: Any) -> Any:
        """Build a new, unfitted estimator; ``overrides`` replace hyper-parameters of the preset.

        Returns
        -------
        estimator
            As :func:`make_model` builds it (the keys are checked the same way).
        """
        params = {k: v.build() if isinstance(v, Preset) else v for k, v in self.params.items()}
        return make_model(self.model, **{**params, **overrides})


#: the LWR of every experiment: a query outside the library's conditions (an end depth or
#: wrist angle held out) is answered by the nearest condition instead of raising
_LWR = Preset("lwr", {"out_of_range": "nearest"})

#: preset name -> :class:`Preset`: the settings the experiments of ``sim`` build models with.
#: A preset named as a model is that model's setting wherever the experiments use it: the
#: insertion's reference force models (``sim.insertion.methods``, method ``"gmr"`` is
#: ``"interp-gmr"``, ``"nearest_lower"`` / ``"nearest_upper"`` are ``"nearest:lower"`` /
#: ``"nearest:upper"``), its closed-loop model selection (``sim.insertion.scoring``), the
#: pushing model selection (``sim.pushing.model_selection``) and ``asm demo``
#: (``sim.demos.pipeline``, with the demo's ``seed`` and ``n_states`` as overrides). The
#: ``":interior"`` variants are the pushing generalization's A, B -> C models
#: (``sim.pushing.generalization``): the class defaults (a query outside the two training
#: angles raises, the mixture unseeded), as that study has always fitted them.
PRESETS: dict[str, Preset] = {
    "lwr": _LWR,
    "nearest": Preset("nearest", {"ties": "first"}),  # the first of two equally near: deeper
    "nearest:lower": Preset("nearest", {"ties": "lower"}),
    "nearest:upper": Preset("nearest", {"ties": "upper"}),
    "stored": Preset("stored"),
    "hmm-gmr": Preset("hmm-gmr", {"n_states": 10, "random_state": 0}),
    "interp-gmr": Preset(
        "interp-gmr", {"n_states": 10, "random_state": 0, "out_of_range": "clamp"}
    ),
    "lwr-registered": Preset("lwr-registered", {"base": _LWR}),
    "lwr:interior": Preset("lwr"),
    "interp-gmr:interior": Preset("interp-gmr", {"n_states": 10, "covariance_type": "full"}),
}


def preset_names() -> list[str]:
    """List the preset names (:data:`PRESETS`).

    Returns
    -------
    list of str

    Examples
    --------
    >>> "lwr:interior" in preset_names()
    True
    """
    return list(PRESETS)


def make_preset(name: str, **overrides: Any) -> Any:
    """Build a new, unfitted sensory model with the experiments' settings.

    Parameters
    ----------
    name : str
        A preset name (:data:`PRESETS`): a model name (aliases, case and ``_`` / ``-``
        folded, as in :func:`canonical_name`), optionally followed by ``":<variant>"``. A
        model without a preset of that name is built with its class defaults.
    **overrides
        Hyper-parameters that replace the preset's (checked as by :func:`make_model`).

    Returns
    -------
    estimator
        An unfitted scikit-learn regressor with ``profile(params)``.

    Raises
    ------
    ValueError
        If the model part of ``name`` names no model, its variant is not a preset, or a key
        of ``overrides`` is not a hyper-parameter of the model.

    Examples
    --------
    >>> make_preset("nearest:upper")
    NearestDemoRegressor(ties='upper')
    >>> make_preset("interp-gmr:interior")
    InterpolatedGMRRegressor()
    """
    if not isinstance(name, str):
        raise ValueError(f"name: expected a preset name (str), got {type(name).__name__}")
    model, sep, variant = name.partition(":")
    key = canonical_name(model) + sep + variant.strip()
    if key in PRESETS:
        return PRESETS[key].build(**overrides)
    if sep:
        raise ValueError(f"name: unknown preset {name!r}; choose from {', '.join(PRESETS)}")
    return make_model(key, **overrides)


def model_names(*, aliases: bool = False) -> list[str]:
    """List the canonical model names (and, with ``aliases=True``, the aliases too).

    Parameters
    ----------
    aliases : bool, default=False
        Also list the aliases (after the canonical names).

    Returns
    -------
    list of str

    Examples
    --------
    >>> model_names()[:3]
    ['lwr', 'nearest', 'stored']
    >>> "gmr" in model_names(aliases=True)
    True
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

    Examples
    --------
    >>> canonical_name("Interp_GMR")
    'interp-gmr'
    >>> canonical_name("hmm")
    'hmm-gmr'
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
    """Return the estimator class of a model name (any accepted spelling).

    Parameters
    ----------
    name : str
        A canonical name or an alias (see :func:`canonical_name`).

    Returns
    -------
    type
        The estimator class (imported on first use).

    Examples
    --------
    >>> model_class("gmr").__name__
    'InterpolatedGMRRegressor'
    """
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

    Examples
    --------
    >>> make_model("lwr", bandwidth=0.03)
    LWRRBFRegressor(bandwidth=0.03)
    >>> make_model("nearest-demo")
    NearestDemoRegressor()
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
