"""The largest deflection over the slab of a sequence of modal states, searched on a grid."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pavedyn.slab.protocol import ModalBasis
from pavedyn.slab.stress import search_grid

FloatArray = NDArray[np.float64]

MAX_TABLE = 20_000_000
"""Most entries (modes × grid points) of the table of mode shapes; above it the grid falls back to
41 × 41 lines (the deflection is smooth, unlike the moments: its peak under a wheel is rounded over
the radius of relative stiffness, 0.7 m for the paper's slab, against 15 cm between lines)."""

_CHUNK = 256
"""States evaluated at once."""


@dataclass(frozen=True)
class PeakDeflection:
    """The largest downward deflection of a sequence of states on a grid of the slab.

    Attributes:
        w: largest deflection [m], downwards positive.
        index: the state it occurs in.
        x, y: where it is [m].
        bound: an upper bound of |w| over the grid and every state [m] (Σ_k |q_k|·max |φ_k|).
    """

    w: float
    index: int
    x: float
    y: float
    bound: float


def peak_deflection(basis: ModalBasis, q: ArrayLike, n: tuple[int, int] | None = None) -> PeakDeflection:
    """The largest downward deflection of the states q (n_t, n_modes) [m] on the grid of
    :func:`~pavedyn.slab.stress.search_grid` (``n`` lines, default 4 per function and at least 41).

    Exact on the grid: the states are taken in descending order of the bound Σ_k |q_k|·max |φ_k|
    (max over the grid), and the search stops when the bound of the next falls below the largest
    deflection found.
    """
    qa = np.asarray(q, dtype=float).reshape(np.shape(q)[0], -1)
    if qa.shape[0] == 0:
        raise ValueError("peak_deflection needs at least one state")
    plate = basis.plate
    xg, yg = search_grid(plate, (basis.M, basis.N), n)
    if n is None and basis.n_modes * xg.size * yg.size > MAX_TABLE:
        xg, yg = search_grid(plate, (basis.M, basis.N), (41, 41))
    X, Y = np.meshgrid(xg, yg, indexing="ij")
    phi = basis.shapes_at(X.ravel(), Y.ravel()).reshape(basis.n_modes, -1)
    bound = np.abs(qa) @ np.abs(phi).max(axis=1)
    order = np.argsort(-bound, kind="stable")
    best, at, point = -np.inf, 0, 0
    for start in range(0, order.size, _CHUNK):
        idx = order[start : start + _CHUNK]
        if bound[idx[0]] < best:
            break
        w = qa[idx] @ phi
        k = int(np.argmax(w))
        if w.flat[k] > best:
            best = float(w.flat[k])
            at, point = int(idx[k // w.shape[1]]), k % w.shape[1]
    return PeakDeflection(best, at, float(X.flat[point]), float(Y.flat[point]), float(bound.max()))
