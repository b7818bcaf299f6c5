"""Former home of :mod:`asm.checks` (the argument checks), kept for the modules that import it.

The checks are public in :mod:`asm.checks`; new code imports them from there.
"""

from __future__ import annotations

from asm.checks import (
    MAGNITUDE_MAX,
    WEIGHT_MAX,
    check_choice,
    check_flag,
    check_int,
    check_magnitude,
    check_radius,
    check_scalar,
    check_seed,
)

__all__ = [
    "MAGNITUDE_MAX",
    "WEIGHT_MAX",
    "check_choice",
    "check_flag",
    "check_int",
    "check_magnitude",
    "check_radius",
    "check_scalar",
    "check_seed",
]
