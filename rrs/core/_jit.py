"""numba's ``njit`` (a dependency), or the function itself where numba is missing.

Kernels written for it use the NumPy subset numba compiles (loops, small ``np.linalg``
calls, no keyword-only arguments); without numba they run as ordinary Python, with the
same results up to rounding (numba calls SciPy's LAPACK, NumPy its own).
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from typing import Any, TypeVar

from rrs.core._optional import require

F = TypeVar("F", bound=Callable[..., Any])

#: Whether numba is installed (its compiled kernels are cached next to their modules).
HAVE_NUMBA = importlib.util.find_spec("numba") is not None


def jit(fn: F) -> F:
    """``numba.njit(cache=True)(fn)``, or ``fn`` where numba is missing.

    numba is imported here, when the first kernel module is imported; a kernel compiles on
    its first call (or loads from the on-disk cache).
    """
    if not HAVE_NUMBA:
        return fn
    compiled: F = require("numba").njit(cache=True)(fn)
    return compiled
