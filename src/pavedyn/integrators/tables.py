"""The tables of a slab tuple (:attr:`pavedyn.coupling.CoupledSystem.slab_arrays`), without numba:
the stability check reads them before any kernel is needed (the kernels register its compiled form)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray


def slab_tables(slab: tuple[Any, ...]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(phi_tab, dphi_tab) of a slab tuple; a 5-tuple (the sine basis's arrays without the tables,
    the convention before tabulated bases) has empty (0, 0) ones. Usable in compiled code too."""
    if len(slab) == 7:
        return slab[5], slab[6]
    return np.zeros((0, 0)), np.zeros((0, 0))
