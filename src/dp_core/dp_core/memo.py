"""Value-keyed memo for the pure set-up computations that every run repeats.

A campaign builds the same controller design, filter design and parameter files for
thousands of cases that differ only in their seed; :func:`memoize` computes each once
per process.  The key is the pickled arguments (equal values give equal keys, so a
changed parameter or file content is a new entry, never a stale hit) and every call
returns a deep copy, so a caller may modify what it gets.  Only for deterministic
functions of their arguments.
"""

from __future__ import annotations

import copy
import functools
import pickle
from collections import OrderedDict
from collections.abc import Callable
from typing import Any, TypeVar

__all__ = ["memoize"]

F = TypeVar("F", bound=Callable[..., Any])

#: Entries kept per memoized function (least recently used dropped first).
CACHE_SIZE = 64


def memoize(fn: F) -> F:
    """``fn`` with its results kept per distinct (pickled) positional arguments."""
    cache: OrderedDict[bytes, Any] = OrderedDict()

    @functools.wraps(fn)
    def wrapper(*args: Any) -> Any:
        key = pickle.dumps(args, protocol=pickle.HIGHEST_PROTOCOL)
        if key in cache:
            cache.move_to_end(key)
            return copy.deepcopy(cache[key])
        value = fn(*args)
        cache[key] = value
        while len(cache) > CACHE_SIZE:
            cache.popitem(last=False)
        return copy.deepcopy(value)

    wrapper.cache_clear = cache.clear  # type: ignore[attr-defined]
    return wrapper  # type: ignore[return-value]
