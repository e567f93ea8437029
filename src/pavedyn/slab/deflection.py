"""The largest deflection over the slab of a sequence of modal states, searched on a grid."""

from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import dataclass
from functools import cache
from typing import cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pavedyn.slab.protocol import ModalBasis
from pavedyn.slab.stress import search_grid

FloatArray = NDArray[np.float64]

MAX_GRID_WORK = 2_000_000
"""Most products ((M + N) × grid points) per state; above it the grid falls back to 41 × 41 lines (the
deflection is smooth, unlike the moments: its peak under a wheel is rounded over the radius of relative
stiffness, 0.7 m for the paper's slab, against 15 cm between lines)."""

_CHUNK_POINTS = 4_000_000
"""Most grid values (states × points) evaluated at once (32 MB)."""


@dataclass(frozen=True)
class PeakDeflection:
    """The largest downward deflection of a sequence of states on a grid of the slab.

    Attributes:
        w: largest deflection [m], downwards positive.
        index: the state it occurs in.
        x, y: where it is [m].
        bound: an upper bound of |w| [m] over the grid and every state, Σ_k |q_k|·max |φ_k| (NaN if a
            state is not finite).
    """

    w: float
    index: int
    x: float
    y: float
    bound: float


def slab_grid(basis: ModalBasis, n: tuple[int, int] | None = None) -> tuple[FloatArray, FloatArray]:
    """The lines x, y [m] on which :func:`peak_deflection` searches: those of
    :func:`~pavedyn.slab.stress.search_grid` (``n``, default 4 per function and at least 41), or 41 × 41
    when a basis is too large for them (:data:`MAX_GRID_WORK`). Read-only: made once per basis."""
    return _slab_grid(cast(Hashable, basis), n)


@cache
def _slab_grid(hashable: Hashable, n: tuple[int, int] | None) -> tuple[FloatArray, FloatArray]:
    basis = cast(ModalBasis, hashable)
    xg, yg = search_grid(basis.plate, (basis.M, basis.N), n)
    if n is None and (basis.M + basis.N) * xg.size * yg.size > MAX_GRID_WORK:
        xg, yg = search_grid(basis.plate, (basis.M, basis.N), (41, 41))
    xg.flags.writeable = False
    yg.flags.writeable = False
    return xg, yg


def _on_grid(basis: ModalBasis, q: FloatArray, xg: FloatArray, yg: FloatArray) -> FloatArray:
    """Deflections (n_states, nx·ny) of flat states q (n_states, n_modes); each state as a batch of one,
    (1, n_modes), which no basis reads as one (M, N) state. A road's modes are not separable in x and
    y: their values on the grid are taken once (:func:`_grid_shapes`), not again for every batch."""
    from pavedyn.slab.road import RoadBasis

    if isinstance(basis, RoadBasis):
        return q @ _grid_shapes(basis, xg.tobytes(), yg.tobytes())
    return basis.deflection_grid(q[:, None, :], xg, yg).reshape(q.shape[0], -1)


@cache
def _grid_shapes(hashable: Hashable, xb: bytes, yb: bytes) -> FloatArray:
    """φ_k on the grid x × y (given as the bytes of float64 arrays), (n_modes, nx·ny), once per basis."""
    basis = cast(ModalBasis, hashable)
    x, y = np.frombuffer(xb), np.frombuffer(yb)
    unit = np.eye(basis.n_modes)
    return np.ascontiguousarray(basis.deflection_grid(unit[:, None, :], x, y).reshape(basis.n_modes, -1))


@cache
def _shape_maxima(hashable: Hashable, n: tuple[int, int] | None) -> FloatArray:
    """max |φ_k| over the grid of each mode k (once per basis: bases are frozen and hashable)."""
    basis = cast(ModalBasis, hashable)
    xg, yg = slab_grid(basis, n)
    out = np.empty(basis.n_modes)
    chunk = max(1, _CHUNK_POINTS // (xg.size * yg.size))
    unit = np.eye(basis.n_modes)
    for start in range(0, basis.n_modes, chunk):
        w = _on_grid(basis, unit[start : start + chunk], xg, yg)
        out[start : start + chunk] = np.abs(w).max(axis=1)
    return out


ANCHOR_EVERY = 8
"""Every this many of the states left to search, one is evaluated outright (:func:`peak_deflection`)."""


def peak_deflection(basis: ModalBasis, q: ArrayLike, n: tuple[int, int] | None = None) -> PeakDeflection:
    """The largest downward deflection of the states q (n_t, n_modes) [m] on the grid of
    :func:`slab_grid`.

    Exact on the grid, without evaluating every state. Each state t deflects at most its bound
    Σ_k |q_k(t)|·max |φ_k| on the grid. The state of the largest bound is evaluated first (through the
    basis's separable ``deflection_grid``); a state whose bound is below the peak found cannot hold the
    maximum. Of the others, every :data:`ANCHOR_EVERY`-th is evaluated; any other state t, whose anchor a
    is the one before it, deflects at most max w_a + Σ_k |q_k(t) − q_k(a)|·max |φ_k|; the states are
    evaluated in descending order of that bound until it falls below the largest deflection found.
    With one mode (the paper's slab) the bound is the state's peak: one or two states are evaluated.
    """
    qa = np.asarray(q, dtype=float).reshape(np.shape(q)[0], -1)
    if qa.shape[0] == 0:
        raise ValueError("peak_deflection needs at least one state")
    xg, yg = slab_grid(basis, n)
    c = _shape_maxima(cast(Hashable, basis), n)
    chunk = max(1, _CHUNK_POINTS // (xg.size * yg.size))
    best, at, point, top = peak_search(qa, c, lambda qs: _on_grid(basis, qs, xg, yg), chunk)
    return PeakDeflection(best, at, float(xg[point // yg.size]), float(yg[point % yg.size]), top)


def peak_search(
    qa: FloatArray, c: FloatArray, on_grid: Callable[[FloatArray], FloatArray], chunk: int
) -> tuple[float, int, int, float]:
    """:func:`peak_deflection`'s search over the states ``qa`` (n_t, n_modes) of a linear field whose
    values at the grid points are ``on_grid(q)`` (n, n_points), each mode's largest |value| there ``c``
    (n_modes,), ``chunk`` states at once: (largest value, its state, its point, the bound
    max_t Σ_k |q_k(t)|·c_k (NaN if a state is not finite))."""
    best, at, point = -np.inf, 0, 0

    def evaluate(idx: NDArray[np.int64]) -> FloatArray:
        nonlocal best, at, point
        peaks = np.empty(idx.size)
        for s0 in range(0, idx.size, chunk):
            part = idx[s0 : s0 + chunk]
            w = on_grid(qa[part])
            k = np.argmax(w, axis=1)
            peaks[s0 : s0 + chunk] = w[np.arange(part.size), k]
            i = int(np.argmax(peaks[s0 : s0 + chunk]))
            if peaks[s0 + i] > best:
                best, at, point = float(peaks[s0 + i]), int(part[i]), int(k[i])
        return peaks

    # One mode (the paper's slab): the one product, the same doubles as matmul's, without its BLAS call.
    own = np.abs(qa) @ c if c.size > 1 else np.abs(qa[:, 0]) * c[0]
    first = int(np.argmax(own))
    evaluate(np.array([first]))
    left = np.flatnonzero(own >= best)
    left = left[left != first]
    if left.size:
        anchors = np.arange(0, left.size, ANCHOR_EVERY)
        anchor_peak = evaluate(left[anchors])
        a = (np.arange(left.size) // ANCHOR_EVERY) * ANCHOR_EVERY
        ql = qa[left]
        bound = np.minimum(own[left], anchor_peak[a // ANCHOR_EVERY] + np.abs(ql - ql[a]) @ c)
        bound[anchors] = -np.inf  # done
        order = np.argsort(-bound, kind="stable")
        start, size = 0, 16
        while start < order.size and bound[order[start]] >= best:
            idx = order[start : start + size]
            evaluate(left[idx[bound[idx] >= best]])
            start += idx.size
            size = min(2 * size, chunk)
    top = float(own.max()) if np.isfinite(own).all() else float("nan")
    return best, at, point, top
