"""The numba decorators of the kernels: the one place that knows numba's private options.

The pieces called in the hot loops take arrays they neither allocate nor keep. Compiled without numba's
reference-counted runtime (NRT) they skip the atomic incref/decref of every array argument on entry and
exit, which cost as much as all their arithmetic (half the RK4 kernel's time, measured with ``perf``).
numba's switch for this is the private target option ``_nrt`` (its nopython flag "nrt"), which a future
numba may rename or drop. Where it is missing, or with ``PAVEDYN_NUMBA_NRT=1`` in the environment, the
same functions compile with plain ``njit``: the same arithmetic, so the same numbers (tested), only slower.
"""

from __future__ import annotations

import os
from typing import Any

from numba import njit


def _has_private_nrt_option() -> bool:
    """Whether this numba accepts ``_nrt`` as a CPU target option (checked without compiling)."""
    try:
        from numba.core.cpu import CPUTargetOptions
        from numba.core.options import TargetOptions

        return isinstance(getattr(CPUTargetOptions, "_nrt", None), TargetOptions.Mapping)
    except (ImportError, AttributeError):
        return False


NO_NRT = os.environ.get("PAVEDYN_NUMBA_NRT") != "1" and _has_private_nrt_option()
"""True when the borrowing pieces are compiled without numba's reference counting."""

_PRIVATE: dict[str, Any] = {"_nrt": False} if NO_NRT else {}  # typed loosely: not in numba's stubs

# error_model="numpy": a division that could raise (Python's model) costs more than the rest of the
# right-hand side, and no division in the kernels can be by zero (ḋc > 0, step h > 0).
jit = njit(cache=True, error_model="numpy")
"""The kernels' decorator: numba's ``njit``, cached on disk."""

jit_borrow = njit(cache=True, error_model="numpy", **_PRIVATE)
"""For functions that neither create nor keep arrays: without reference counting where numba allows."""
