"""The two recording types as the preprocessing steps know them: a dependency inversion.

:class:`asm.data.Demonstration` and :class:`asm.data.DemonstrationLibrary` offer steps of
:mod:`asm.preprocessing` as methods (``trim``, ``split``, ``to_frame``, ``from_log``,
``wrench_frame``), and those steps take and return recordings. So that neither package imports
the other both ways, :mod:`asm.preprocessing` does not import :mod:`asm.data`: its steps check
their arguments against the two bases below, which the two classes derive from (and nothing
else does), and build a library (:func:`asm.preprocessing.library_from_log`) with
:func:`new_library`, which makes an instance of the class :mod:`asm.data` registered here when
it was imported. A recording exists only once :mod:`asm.data` is imported, so a step given a
recording always finds the class.

Examples
--------
>>> import numpy as np
>>> from asm._recording_types import LibraryBase, RecordingBase, new_library
>>> from asm.data import Demonstration, DemonstrationLibrary
>>> demo = Demonstration(np.linspace(0.0, 1.0, 11), np.zeros((11, 1)), np.zeros((11, 6)))
>>> isinstance(demo, RecordingBase), isinstance(demo, LibraryBase)
(True, False)
>>> type(new_library([demo])) is DemonstrationLibrary
True
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, TypeVar

__all__ = ["LibraryBase", "RecordingBase", "new_library", "register_library"]


class RecordingBase:
    """Base of :class:`asm.data.Demonstration`: ``isinstance(x, RecordingBase)`` asks for one."""

    __slots__ = ()


class LibraryBase:
    """Base of :class:`asm.data.DemonstrationLibrary`, the collection of recordings."""

    __slots__ = ()


#: the library class :func:`new_library` builds (:class:`asm.data.DemonstrationLibrary`)
_LIBRARY: list[type[LibraryBase]] = []

_L = TypeVar("_L", bound=type[LibraryBase])


def register_library(cls: _L) -> _L:
    """Make ``cls`` the class :func:`new_library` builds (a class decorator; asm.data's own).

    Parameters
    ----------
    cls : type
        A subclass of :class:`LibraryBase` whose ``__init__`` takes ``(demos, param_names)``.

    Returns
    -------
    type
        ``cls`` itself.
    """
    if not (isinstance(cls, type) and issubclass(cls, LibraryBase)):
        raise TypeError(f"cls: expected a subclass of LibraryBase, got {cls!r}")
    _LIBRARY[:] = [cls]
    return cls


def new_library(demos: Sequence[RecordingBase], param_names: Sequence[str] | None = None) -> Any:
    """Build the registered library of ``demos`` (:class:`asm.data.DemonstrationLibrary`).

    Parameters
    ----------
    demos : sequence of asm.data.Demonstration
        The recordings, in order.
    param_names : sequence of str, optional
        The task parameters' names, as :class:`asm.data.DemonstrationLibrary` takes them.

    Returns
    -------
    asm.data.DemonstrationLibrary
        The library.
    """
    if not _LIBRARY:  # no recording can exist before asm.data is imported
        raise RuntimeError("no library class is registered: import asm.data first")
    return _LIBRARY[0](demos, param_names)  # type: ignore[call-arg]
