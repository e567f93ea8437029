"""Fields over the slab from the stored states of a passage: the deflection or the bottom-fibre stress at
an instant, and the largest bottom-fibre stress at every point over the whole passage (the peak-stress map).

The states are those the stresses of a passage are computed from (:mod:`pavedyn.stresses`): the modal
coordinates q at the stored instants (every ``output_dt`` and both ends of each segment), with the axle
loads and positions of the same instants. The deflection is the modal sum w = Σ q_k·φ_k of q itself; the
stress is the module's decomposition, the dynamic remainder q − q_static in the basis plus the reference
model's static stress of the tyre patches (:func:`pavedyn.stresses.moments_on_grid`, the one
implementation, used here and for ``sigma_max_MPa``). Stresses are the largest principal stress σ1 of the
bottom fibre, tension positive [Pa].

Over a road of slabs (:class:`~pavedyn.slab.road.RoadBasis`) each slab's field is that slab's own: its
modal coordinates V_s·q in its own basis, and for stresses its own :class:`~pavedyn.stresses.StressModel`
with the joints' reference terms (:func:`pavedyn.stresses.road_slab_terms`, the split the per-slab
``sigma_max_MPa_s<s>`` are taken from), on lines of its own (:class:`RoadGrid`); the slabs' arrays are
joined along the road's x with a NaN column in each joint's opening.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import pairwise
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from pavedyn.slab.plate import Plate
from pavedyn.slab.protocol import ModalBasis
from pavedyn.stresses import StressModel, moments_on_grid, sigma_1

if TYPE_CHECKING:
    from pavedyn.slab.road import Road, RoadBasis
    from pavedyn.stresses import RoadStressModel

FloatArray = NDArray[np.float64]

FIELD_SPACING = 0.05
"""Default spacing [m] of the grid of a field or map (121 × 76 points on the paper's 6 × 3.75 m slab)."""

MAP_CHUNK = 32
"""Stored instants evaluated at once by :func:`peak_stress_map` (bounds its memory: 32 × 3 moment fields)."""


@dataclass(frozen=True)
class PassageStates:
    """The stored instants of a passage: what its fields and probe histories come from.

    Attributes:
        t: times of the stored instants [s], shape (n_s,): every ⌊output_dt/dt⌋ steps and both ends of each
            segment (a segment end appears twice, the left and the right limit).
        q: modal coordinates [m] at those instants, shape (n_s, n_modes), in the integrators' flat mode
            order (row-major (m, n) for the sine basis, ascending ω² for the free-edge basis).
        P: axle loads, downwards positive [N], shape (n_s, n_axles).
        x: axle positions [m], shape (n_s, n_axles).
        q_static: the static modal response to the loads as the dynamics apply them, shape of ``q``
            (:func:`pavedyn.quasistatic.static_modal_response`); None when no stresses were asked for.
        w_probe: deflection at each probe [m], downwards positive, shape (n_s, n_probes), as the
            integrator observed it; None without probes.
        sigma_probe: largest principal bottom-fibre stress σ1 at each probe [Pa], tension positive, shape
            (n_s, n_probes); None without stresses.
    """

    t: FloatArray
    q: FloatArray
    P: FloatArray
    x: FloatArray
    q_static: FloatArray | None = None
    w_probe: FloatArray | None = None
    sigma_probe: FloatArray | None = None

    def nearest(self, t: float) -> int:
        """Index of the stored instant nearest ``t`` [s] (the first of two equal ones: a segment end's
        left limit); raises ValueError for a t outside the passage."""
        if not (np.isfinite(t) and self.t[0] <= t <= self.t[-1]):
            raise ValueError(f"t = {t!r} s lies outside the passage, {self.t[0]:g} ≤ t ≤ {self.t[-1]:g} s")
        return int(np.argmin(np.abs(self.t - t)))


def field_grid(plate: Plate, grid: tuple[int, int] | None = None) -> tuple[FloatArray, FloatArray]:
    """Equally spaced lines x (nx,) and y (ny,) [m] over the slab, edges included: ``grid`` = (nx, ny),
    or None for lines :data:`FIELD_SPACING` apart at most."""
    if grid is None:
        grid = (math.ceil(plate.lx / FIELD_SPACING) + 1, math.ceil(plate.ly / FIELD_SPACING) + 1)
    if len(grid) != 2 or any(int(n) != n or n < 2 for n in grid):
        raise ValueError(f"grid = {grid!r}: give (nx, ny), two integers ≥ 2")
    return np.linspace(0.0, plate.lx, int(grid[0])), np.linspace(0.0, plate.ly, int(grid[1]))


def map_grid(
    plate: Plate, paths: Sequence[float], grid: tuple[int, int] | None = None
) -> tuple[FloatArray, FloatArray]:
    """The grid of :func:`field_grid` with a line y = const along every wheel path added: the stress
    under a wheel peaks on its path, so the map meets the peak across the path exactly (along the path,
    every line x = const is passed by the wheel, to within v·output_dt)."""
    xg, yg = field_grid(plate, grid)
    return xg, np.unique(np.concatenate([yg, np.clip(np.asarray(paths, dtype=float), 0.0, plate.ly)]))


def deflection_field(basis: ModalBasis, q: FloatArray, xg: FloatArray, yg: FloatArray) -> FloatArray:
    """w = Σ q_k·φ_k(x, y) [m], downwards positive, of one state q (n_modes,) on the grid xg × yg,
    shape (nx, ny)."""
    X, Y = np.meshgrid(xg, yg, indexing="ij")
    return basis.deflection(np.reshape(q, np.shape(basis.omega2)), X, Y)


def stress_field(
    model: StressModel,
    q_rem: FloatArray,
    P: FloatArray,
    x: FloatArray,
    xg: FloatArray,
    yg: FloatArray,
    c_extra: FloatArray | None = None,
) -> FloatArray:
    """σ1 [Pa] of one stored state on the grid xg × yg, shape (nx, ny): its dynamic remainder q_rem
    (n_modes,) and its axle loads P [N] at x [m] (n_axles,) (:func:`pavedyn.stresses.moments_on_grid`);
    ``c_extra`` (M, N) [m], reference coefficients added (a road's joints), or None."""
    extra = None if c_extra is None else c_extra[None]
    M = moments_on_grid(model, q_rem[None, :], P[None, :], x[None, :], xg, yg, extra)
    return sigma_1(model.basis.plate.h, np.stack(M, axis=-1))[0]


def peak_stress_map(
    model: StressModel, states: PassageStates, xg: FloatArray, yg: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """The largest σ1 [Pa] at every point of the grid xg × yg over the stored instants of a passage, and
    the time [s] at which each point has it; each (nx, ny). Needs ``states.q_static``."""
    if states.q_static is None:
        raise ValueError("peak_stress_map: the passage has no static modal response (run with stresses)")
    return _peak_over(model, states.q - states.q_static, states.P, states.x, states.t, xg, yg)


def _peak_over(
    model: StressModel,
    q_rem: FloatArray,
    P: FloatArray,
    x: FloatArray,
    t: FloatArray,
    xg: FloatArray,
    yg: FloatArray,
    coefficients: Callable[[slice], FloatArray] | None = None,
) -> tuple[FloatArray, FloatArray]:
    """The largest σ1 [Pa] on xg × yg over the states (q_rem, P, x) at the times t [s], and when; the
    reference coefficients ``coefficients(instants)`` (n, M, N) [m] added (a road's joints), or None."""
    peak = np.full((xg.size, yg.size), -np.inf)
    when = np.zeros((xg.size, yg.size))
    h = model.basis.plate.h
    for start in range(0, t.size, MAP_CHUNK):
        at = slice(start, start + MAP_CHUNK)
        extra = None if coefficients is None else coefficients(at)
        M = moments_on_grid(model, q_rem[at], P[at], x[at], xg, yg, extra)
        s = sigma_1(h, np.stack(M, axis=-1))  # (chunk, nx, ny)
        i = np.argmax(s, axis=0)
        best = np.take_along_axis(s, i[None], axis=0)[0]
        better = best > peak
        peak = np.where(better, best, peak)
        when = np.where(better, t[at][i], when)
    return peak, when


@dataclass(frozen=True)
class RoadGrid:
    """The lines of a field over a road of slabs: each slab's own lines x (from its leading edge, so
    that each slab's values are those of its own model at its own points) and one set of lines y
    across (the same width for every slab).

    Attributes:
        starts: x_s of each slab's leading edge in road coordinates [m].
        local: each slab's lines x [m], 0 ≤ x ≤ lx_s, increasing.
        y: lines y [m], 0 ≤ y ≤ ly.
        gaps: (x_start, x_end) [m] of each joint's opening.
    """

    starts: tuple[float, ...]
    local: tuple[FloatArray, ...]
    y: FloatArray
    gaps: tuple[tuple[float, float], ...]

    @property
    def x(self) -> FloatArray:
        """The road's lines x [m] (non-decreasing): each slab's, x_s + local, with the middle of each
        joint's opening between them (a NaN column of :meth:`join`)."""
        parts: list[FloatArray] = []
        for s, (x0, xl) in enumerate(zip(self.starts, self.local, strict=True)):
            if s:
                lo, hi = self.gaps[s - 1]
                parts.append(np.array([0.5 * (lo + hi)]))
            parts.append(x0 + xl)
        return np.concatenate(parts)

    @property
    def slab(self) -> NDArray[np.int64]:
        """The slab of each line of :attr:`x`, from 1; 0 at a joint's column."""
        parts: list[NDArray[np.int64]] = []
        for s, xl in enumerate(self.local):
            if s:
                parts.append(np.zeros(1, dtype=np.int64))
            parts.append(np.full(xl.size, s + 1, dtype=np.int64))
        return np.concatenate(parts)

    def join(self, parts: Sequence[FloatArray]) -> FloatArray:
        """The slabs' arrays (nx_s, ny) joined along x, a NaN column in each joint: (nx, ny) on
        :attr:`x` × :attr:`y`."""
        gap = np.full((1, self.y.size), np.nan)
        out: list[FloatArray] = []
        for s, part in enumerate(parts):
            if s:
                out.append(gap)
            out.append(part)
        return np.concatenate(out, axis=0)


def road_grid(road: Road, grid: tuple[int, int] | None = None, paths: Sequence[float] = ()) -> RoadGrid:
    """Lines over a road (:class:`RoadGrid`): on each slab those of :func:`field_grid` of the slab
    (``grid`` = (nx, ny): nx lines along each slab, edges included, ny across; None for lines
    :data:`FIELD_SPACING` apart at most), with a line y = const along every wheel path of ``paths`` (as
    :func:`map_grid`)."""
    local: list[FloatArray] = []
    y = np.zeros(0)
    for slab in road.slabs:
        xg, y = map_grid(slab.plate, paths, grid) if paths else field_grid(slab.plate, grid)
        local.append(xg)
    ends = road.intervals
    gaps = tuple((hi, lo) for (_, hi), (lo, _) in pairwise(ends))
    return RoadGrid(road.starts, tuple(local), y, gaps)


def road_deflection_field(basis: RoadBasis, q: FloatArray, grid: RoadGrid) -> FloatArray:
    """w [m], downwards positive, of the road's state q (n_modes,) on ``grid``, (nx, ny): on each slab
    :func:`deflection_field` of its own basis and coordinates V_s·q; NaN in the joints."""
    parts = [
        deflection_field(b, basis.slab_coordinates(q, s), grid.local[s], grid.y)
        for s, b in enumerate(basis.slab_bases)
    ]
    return grid.join(parts)


def road_stress_field(
    model: RoadStressModel,
    q: FloatArray,
    q_static: FloatArray,
    P: FloatArray,
    x: FloatArray,
    grid: RoadGrid,
) -> FloatArray:
    """σ1 [Pa] of one stored state over a road on ``grid``, (nx, ny): the road's modal coordinates q and
    its static response q_static (n_modes,), the axle loads P [N] at x [m] in road coordinates
    (n_axles,); on each slab :func:`stress_field` of its own model, remainder and joints' terms
    (:func:`pavedyn.stresses.road_slab_terms`); NaN in the joints."""
    from pavedyn.stresses import road_slab_terms

    parts = []
    for terms in road_slab_terms(model, q[None], P[None], x[None], q_static[None]):
        c = terms.extra.coefficients(0)
        local = grid.local[terms.slab]
        parts.append(stress_field(terms.model, terms.p_rem[0], P, terms.x[0], local, grid.y, c))
    return grid.join(parts)


def road_peak_stress_map(
    model: RoadStressModel, states: PassageStates, grid: RoadGrid
) -> tuple[FloatArray, FloatArray]:
    """The largest σ1 [Pa] at every point of ``grid`` over the stored instants of a passage over a road,
    and when [s]; each (nx, ny), NaN in the joints. Slab by slab, as :func:`peak_stress_map` of the
    slab's own model, remainder and joints' terms (:func:`pavedyn.stresses.road_slab_terms`). Needs
    ``states.q_static``."""
    from pavedyn.stresses import road_slab_terms

    if states.q_static is None:
        raise ValueError("peak_stress_map: the passage has no static modal response (run with stresses)")
    peaks, whens = [], []
    for terms in road_slab_terms(model, states.q, states.P, states.x, states.q_static):
        local = grid.local[terms.slab]
        peak, when = _peak_over(
            terms.model, terms.p_rem, states.P, terms.x, states.t, local, grid.y, terms.extra.coefficients
        )
        peaks.append(peak)
        whens.append(when)
    return grid.join(peaks), grid.join(whens)
