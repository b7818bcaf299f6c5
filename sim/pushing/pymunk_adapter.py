"""The one place that uses pymunk below its public API: the planar scene's fast control tick.

The compliant wrist's tick (:meth:`sim.pushing.planar_scene.PlanarScene.advance`) applies
the wrist spring and steps the space up to a few hundred times per control period. pymunk's
public wrappers (``Body.position``, ``Body.apply_force_at_world_point``, ``Space.step``)
each build a ``Vec2d`` or check deferred work; this module calls the same chipmunk C
functions the wrappers call (``pymunk._chipmunk.lib``) on the C handles the wrappers hold
(``Body._body``, ``Space._space``). The results are the wrappers' to the bit
(``tests/test_pymunk_adapter.py`` checks the contract against public pymunk).

What is relied on, in pymunk 7 (``pyproject.toml`` caps ``pymunk<8``; CI pins 7.4.0):

- ``pymunk._chipmunk.lib`` with ``cpBodyGetPosition``, ``cpBodyGetVelocity``,
  ``cpBodyGetAngle``, ``cpBodyGetAngularVelocity``, ``cpBodyGetTorque``, ``cpBodySetTorque``,
  ``cpBodyApplyForceAtWorldPoint`` and ``cpSpaceStep``;
- ``Body._body`` and ``Space._space``, the C handles;
- ``Space._bodies_to_check``, ``_add_later``, ``_remove_later`` and
  ``_post_step_callbacks``: the work ``Space.step`` does besides ``cpSpaceStep`` (the first
  step's mass checks, additions and removals deferred during a step, post-step callbacks).
  While all four are empty, ``cpSpaceStep`` alone is ``Space.step``.

Without any of these (another pymunk layout), :func:`supports` is False and the scene uses
the public API only.
"""

from __future__ import annotations

from typing import Any

try:
    from pymunk._chipmunk import lib as _lib
except ImportError:  # pragma: no cover - another pymunk layout: the public API only
    _lib = None

__all__ = [
    "DEFERRED",
    "FUNCTIONS",
    "body_handle",
    "functions",
    "idle",
    "space_handle",
    "supports",
]

#: The chipmunk C functions the fast tick calls (names in ``pymunk._chipmunk.lib``).
FUNCTIONS = (
    "cpBodyGetPosition",
    "cpBodyGetVelocity",
    "cpBodyGetAngle",
    "cpBodyGetAngularVelocity",
    "cpBodyGetTorque",
    "cpBodySetTorque",
    "cpBodyApplyForceAtWorldPoint",
    "cpSpaceStep",
)
#: ``Space`` attributes holding the work ``Space.step`` does besides ``cpSpaceStep``.
DEFERRED = ("_bodies_to_check", "_add_later", "_remove_later", "_post_step_callbacks")


def supports(space: Any, *bodies: Any) -> bool:
    """Whether the C functions, handles and deferred-work fields exist for these objects."""
    return (
        _lib is not None
        and all(hasattr(_lib, f) for f in FUNCTIONS)
        and hasattr(space, "_space")
        and all(hasattr(space, a) for a in DEFERRED)
        and all(hasattr(b, "_body") for b in bodies)
    )


def functions() -> Any:
    """Return ``pymunk._chipmunk.lib`` (its :data:`FUNCTIONS`); call only if :func:`supports`."""
    return _lib


def body_handle(body: Any) -> Any:
    """Return the C handle of a ``pymunk.Body`` (the first argument of the ``cpBody*`` calls)."""
    return body._body


def space_handle(space: Any) -> Any:
    """Return the C handle of a ``pymunk.Space`` (the first argument of ``cpSpaceStep``)."""
    return space._space


def idle(space: Any) -> bool:
    """Whether ``Space.step`` has nothing to do besides ``cpSpaceStep`` (no deferred work)."""
    return not (
        space._bodies_to_check
        or space._add_later
        or space._remove_later
        or space._post_step_callbacks
    )
