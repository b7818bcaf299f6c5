"""Former home of :mod:`asm.lazy` (lazy package exports), kept for the modules that import it.

:func:`~asm.lazy.lazy_exports` is public in :mod:`asm.lazy`; new code imports it from there.
"""

from __future__ import annotations

from asm.lazy import lazy_exports

__all__ = ["lazy_exports"]
