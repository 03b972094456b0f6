"""Compiled kernels for the per-step hot paths (numba), with a plain-Python fallback.

The physics is written once, as plain Python loops over floats and arrays in the
modules that own it (waves, wind, vessel, wave motion); :func:`jit` compiles it with
numba (``nopython``, ``cache=True``: compiled once per machine into ``__pycache__``)
when numba is importable, and returns the function unchanged otherwise, so the same
source runs, slowly, without numba.  ``DP_NO_JIT=1`` forces the fallback (to compare
or debug).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

__all__ = ["HAVE_NUMBA", "jit", "py_max", "py_min"]

try:
    if os.environ.get("DP_NO_JIT", "") not in ("", "0"):
        raise ImportError("DP_NO_JIT set")
    import numba

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - numba is a pinned dependency
    numba = None
    HAVE_NUMBA = False


def jit(fn: Callable[..., Any]) -> Callable[..., Any]:
    """``numba.njit(cache=True)`` of ``fn`` (no fastmath: IEEE results), or ``fn`` itself.

    The GIL is kept: the kernels run for microseconds, nothing runs them in parallel
    threads, and releasing and retaking it on every call is pure overhead.
    """
    if not HAVE_NUMBA:
        return fn
    return numba.njit(cache=True, fastmath=False)(fn)


@jit
def py_max(a: float, b: float) -> float:
    """Python's ``max(a, b)`` in a kernel: the first unless the second is larger."""
    return b if b > a else a


@jit
def py_min(a: float, b: float) -> float:
    """Python's ``min(a, b)`` in a kernel: the first unless the second is smaller."""
    return b if b < a else a
