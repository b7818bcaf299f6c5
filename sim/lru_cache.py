"""A small least-recently-used cache that hands out copies (the experiments' caches of costly runs).

The scorers keep what is costly to make and cheap to copy: recorded libraries and held-out
demonstrations (:mod:`sim.insertion.scoring_cache`), taught pushing skills
(:mod:`sim.pushing.scoring`). Each entry is copied in and out, so a caller that changes what
it got never changes what the next caller gets, and the number of entries is bounded.
"""

from __future__ import annotations

import copy
from collections import OrderedDict
from typing import Any

__all__ = ["LRUCache"]


class LRUCache:
    """A small least-recently-used cache whose entries callers cannot corrupt.

    :meth:`get` and :meth:`put` hand out deep copies, and the cache keeps its own copy: what
    one caller does to the object it got (a demonstration's arrays written into, a list
    appended to) never reaches the next caller. Copying the paper's library costs about
    10 ms (recording it about 2 s); a planar pushing skill about 1 ms (teaching it about 5 s).

    Parameters
    ----------
    maxsize : int
        Most entries kept; the least recently used one is dropped beyond it.

    Examples
    --------
    >>> from sim.lru_cache import LRUCache
    >>> cache = LRUCache(maxsize=2)
    >>> for key in "abc":  # the third entry drops the least recently used one
    ...     _ = cache.put(key, [1, 2])
    >>> list(cache.keys())
    ['b', 'c']
    """

    def __init__(self, maxsize: int) -> None:
        self.maxsize = int(maxsize)
        self._data: OrderedDict[tuple, Any] = OrderedDict()

    def __len__(self) -> int:
        """Return the number of entries."""
        return len(self._data)

    def __contains__(self, key: tuple) -> bool:
        """Return whether ``key`` has an entry (does not mark it used)."""
        return key in self._data

    def keys(self) -> list[tuple]:
        """Return the keys, least recently used first."""
        return list(self._data)

    def get(self, key: tuple) -> Any:
        """Return a private copy of the entry ``key`` (KeyError if absent); marks it used."""
        value = self._data[key]
        self._data.move_to_end(key)
        return copy.deepcopy(value)

    def put(self, key: tuple, value: Any) -> Any:
        """Store a copy of ``value`` under ``key`` and return ``value`` (the caller's)."""
        self._data[key] = copy.deepcopy(value)
        self._data.move_to_end(key)
        while len(self._data) > self.maxsize:
            self._data.popitem(last=False)
        return value

    def clear(self) -> None:
        """Drop every entry."""
        self._data.clear()
