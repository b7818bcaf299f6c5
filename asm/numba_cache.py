"""Where asm caches its numba kernels: outside the package folders.

numba's on-disk cache (``cache=True``) would by default write next to the source, in
``site-packages/asm/__pycache__``; such a file survives ``pip uninstall`` and leaves an
``asm`` folder without ``__init__.py`` that a later editable install cannot import past
(issue 23). :func:`cache_dir` names the folder asm uses instead (``NUMBA_CACHE_DIR`` when it
is set, else ``$XDG_CACHE_HOME/asm/numba``, by default ``~/.cache/asm/numba``) and
:func:`numba_cache_dir` is the block inside which ``cache=True`` dispatchers are created to
be cached there: :mod:`asm._control_kernels` (the DMP and admittance kernels) and
:mod:`sim.insertion.kernels` (the insertion environment's per-tick kernels) both use it.
numba itself is imported only when the block is entered.

"""

from __future__ import annotations

import contextlib
import os

__all__ = ["cache_dir", "numba_cache_dir"]


def cache_dir() -> str:
    """Return the folder asm's numba kernels are cached in (outside the package folders).

    Returns
    -------
    str
        ``NUMBA_CACHE_DIR`` when it is set (numba's own setting), else
        ``$XDG_CACHE_HOME/asm/numba`` (``~/.cache/asm/numba`` without ``XDG_CACHE_HOME``).

    Examples
    --------
    >>> import os
    >>> cache_dir() == os.environ.get("NUMBA_CACHE_DIR") or cache_dir().endswith(
    ...     os.path.join("asm", "numba")
    ... )
    True
    """
    given = os.environ.get("NUMBA_CACHE_DIR", "")
    if given:
        return given
    base = os.environ.get("XDG_CACHE_HOME", "") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "asm", "numba")


@contextlib.contextmanager
def numba_cache_dir():
    """Create ``cache=True`` dispatchers inside this block to cache them in :func:`cache_dir`.

    numba picks a dispatcher's cache folder when the dispatcher is created; inside the
    block its ``config.CACHE_DIR`` is :func:`cache_dir` (numba's user-provided locator,
    with a subfolder per source folder), and it is restored after, so numba functions of
    other packages keep numba's defaults. A folder that cannot be created or written
    leaves numba's own choice.

    Examples
    --------
    >>> import importlib.util
    >>> if importlib.util.find_spec("numba") is not None:  # the 'fast' extra
    ...     from numba.core import config
    ...     with numba_cache_dir():
    ...         inside = config.CACHE_DIR
    ...     print(inside == cache_dir())
    ... else:
    ...     print(True)
    True
    """
    from numba.core import config

    before = config.CACHE_DIR
    if not before:
        config.CACHE_DIR = cache_dir()
    try:
        yield
    finally:
        config.CACHE_DIR = before
