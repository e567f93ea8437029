"""The largest deflection over the slab of a sequence of modal states, searched on a grid."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from pavedyn.slab.protocol import ModalBasis
from pavedyn.slab.stress import search_grid

MAX_GRID_WORK = 2_000_000
"""Most products (slab functions × grid points) per state; above it the grid falls back to 41 × 41
lines (the deflection is smooth, unlike the moments: its peak under a wheel is rounded over the radius
of relative stiffness, 0.7 m for the paper's slab, against 15 cm between lines)."""

_CHUNK_POINTS = 4_000_000
"""Grid values (states × points) evaluated at once (32 MB)."""


@dataclass(frozen=True)
class PeakDeflection:
    """The largest downward deflection of a sequence of states on a grid of the slab.

    Attributes:
        w: largest deflection [m], downwards positive.
        index: the state it occurs in.
        x, y: where it is [m].
        abs_max: the largest |w| [m] over the grid and the states (upwards as well as downwards); NaN
            if a state is not finite.
    """

    w: float
    index: int
    x: float
    y: float
    abs_max: float


def peak_deflection(basis: ModalBasis, q: ArrayLike, n: tuple[int, int] | None = None) -> PeakDeflection:
    """The largest downward deflection of the states q (n_t, n_modes) [m] on the grid of
    :func:`~pavedyn.slab.stress.search_grid` (``n`` lines, default 4 per function and at least 41;
    41 × 41 for a basis of more than :data:`MAX_GRID_WORK` / 41² functions), every state evaluated."""
    qa = np.asarray(q, dtype=float).reshape(np.shape(q)[0], -1)
    if qa.shape[0] == 0:
        raise ValueError("peak_deflection needs at least one state")
    plate = basis.plate
    xg, yg = search_grid(plate, (basis.M, basis.N), n)
    if n is None and (basis.M + basis.N) * xg.size * yg.size > MAX_GRID_WORK:
        xg, yg = search_grid(plate, (basis.M, basis.N), (41, 41))
    chunk = max(1, _CHUNK_POINTS // (xg.size * yg.size))
    best, at, point, abs_max = -np.inf, 0, 0, 0.0
    for start in range(0, qa.shape[0], chunk):
        w = basis.deflection_grid(qa[start : start + chunk], xg, yg).reshape(-1, xg.size * yg.size)
        k = int(np.argmax(w))
        if w.flat[k] > best:
            best, at, point = float(w.flat[k]), start + k // w.shape[1], k % w.shape[1]
        abs_max = float(np.maximum(abs_max, np.abs(w).max()))  # NaN propagates
    return PeakDeflection(best, at, float(xg[point // yg.size]), float(yg[point % yg.size]), abs_max)
